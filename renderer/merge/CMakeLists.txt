# exrmerge: the exact merge of partial renders. Needs only common/ (not Embree).
add_library(darkroom_merge
  merge.cpp
  merge_checks.cpp
  merge_load.cpp
  compare.cpp
)
target_link_libraries(darkroom_merge PUBLIC darkroom_common fmt::fmt PRIVATE darkroom_warnings)
add_dependencies(darkroom_merge darkroom_oiio)  # loaded at run time, not linked

add_executable(exrmerge exrmerge_main.cpp)
target_link_libraries(exrmerge PRIVATE darkroom_merge darkroom_common CLI11::CLI11 fmt::fmt darkroom_warnings)

# exrcompare: the statistical comparison with a reference render (compare.h).
add_executable(exrcompare exrcompare_main.cpp)
target_link_libraries(exrcompare PRIVATE darkroom_merge darkroom_common CLI11::CLI11 fmt::fmt darkroom_warnings)
