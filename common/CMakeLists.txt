configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.h @ONLY)

add_library(darkroom_common
  allocator.cpp
  image.cpp
  image_io.cpp
  exr_parts.cpp
  partial_render.cpp
  synthetic_sky.cpp
)
target_include_directories(darkroom_common PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(darkroom_common
  PUBLIC TBB::tbb fmt::fmt
  PRIVATE darkroom_warnings PkgConfig::OIIO OpenEXR::OpenEXR Imath::Imath)
# Bit-identical results from every clone of a pixel kernel (common/simd.h): no FMA contraction.
target_compile_options(darkroom_common PRIVATE -ffp-contract=off)
