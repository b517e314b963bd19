# denoise: NFOR on the halves of partial renders. Beside the merge code it calls (its checks
# and merges are exrmerge's); needs only common/ and the merge library (not Embree).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(darkroom_denoise
  denoise.cpp
  denoise_input.cpp
  variance.cpp
  outliers.cpp
  nfor.cpp
  nl_means.cpp
  nl_means_exact.cpp
  patch_distance.cpp
  regression.cpp
  regression_exact.cpp
)
target_link_libraries(darkroom_denoise
  PUBLIC darkroom_merge darkroom_common fmt::fmt
  PRIVATE darkroom_warnings Eigen3::Eigen TBB::tbb)
# As for the tone operators (tonemap/CMakeLists.txt): selects vectorise without trapping math,
# and no FMA contraction, so every CPU clone of a kernel (common/simd.h) rounds alike.
target_compile_options(darkroom_denoise PRIVATE -fno-trapping-math -ffp-contract=off)
# The regression's 16-lane vectors cross only always-inline functions: no ABI is involved.
target_compile_options(darkroom_denoise PRIVATE -Wno-psabi)

add_executable(denoise denoise_main.cpp)
target_link_libraries(denoise PRIVATE darkroom_denoise darkroom_common CLI11::CLI11 fmt::fmt
                      TBB::tbb darkroom_warnings)
