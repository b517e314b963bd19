add_library(darkroom_tonemap
  luminance.cpp
  percentiles.cpp
  operator.cpp
  bad_pixels.cpp
  reinhard_global.cpp
  drago.cpp
  display_encoding.cpp
  tone_operators.cpp
  batch.cpp
  durand.cpp
  lifted_noise.cpp
  bilateral_exact.cpp
  bilateral_grid.cpp
  gaussian_blur.cpp
  gaussian_deriche.cpp
  gaussian_fir.cpp
  gaussian_decimated.cpp
  reinhard_local.cpp
  reinhard_local_scan.cpp
  noise_gain.cpp
  noise_bands.cpp
  display_compare.cpp
  radiance_series.cpp
  tmqi.cpp
  agx.cpp
  pbr_neutral.cpp
  aces.cpp
  contact_sheet.cpp
  text_render.cpp
)
target_link_libraries(darkroom_tonemap PUBLIC darkroom_common
                      PRIVATE darkroom_warnings Freetype::Freetype Fontconfig::Fontconfig)
add_dependencies(darkroom_tonemap darkroom_oiio)  # loaded at run time, not linked
# -fno-trapping-math lets GCC vectorise the selects in the pixel loops (fast_math.h); it changes
# no result: we never read floating-point exception flags, and IEEE arithmetic and its order are
# kept. -ffp-contract=off keeps a*b+c two roundings in the AVX2+FMA clones too (common/simd.h),
# so every clone computes bit-identical results.
target_compile_options(darkroom_tonemap PRIVATE -fno-trapping-math -ffp-contract=off)
# The 8-lane vectors of luminance.h cross only always-inline functions: no ABI is involved.
target_compile_options(darkroom_tonemap PUBLIC -Wno-psabi)
# Drago's table lookup is a gather; GCC 12's generic tuning emulates gathers with scalar loads
# (and inserts), which cost more than the arithmetic the table saves. This lets the AVX2 and
# AVX-512 clones use vgatherdps.
# (A GCC tuning flag: clang, used only by the fuzz build, neither knows nor needs it.)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(drago.cpp PROPERTIES COMPILE_OPTIONS -mtune-ctrl=use_gather)
endif()

add_executable(tonemap tonemap_main.cpp)
target_link_libraries(tonemap PRIVATE darkroom_tonemap CLI11::CLI11 darkroom_warnings)
