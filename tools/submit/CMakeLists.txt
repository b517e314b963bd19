# darkroom-submit: the cluster front end (Slurm job arrays, GNU parallel). C++ rather than a
# script because it reads parts with exrmerge's own reader (a truncated part, another scene's hash)
# and hashes the scene with render's parser: the same answers as the programs it drives.
add_library(darkroom_submit STATIC submit_plan.cpp part_scan.cpp submit_backends.cpp)
target_include_directories(darkroom_submit PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darkroom_submit PUBLIC darkroom_merge darkroom_common fmt::fmt PRIVATE darkroom_warnings)

add_executable(darkroom-submit darkroom_submit_main.cpp)
target_link_libraries(darkroom-submit PRIVATE darkroom_submit darkroom_renderer CLI11::CLI11 darkroom_warnings)
add_dependencies(darkroom-submit render exrmerge)  # it runs them, from the same bin/ folder
