add_executable(hdrgen hdrgen.cpp)
target_link_libraries(hdrgen PRIVATE darkroom_common CLI11::CLI11 fmt::fmt darkroom_warnings)
add_dependencies(hdrgen darkroom_oiio)  # loaded at run time, not linked
add_subdirectory(bench)
