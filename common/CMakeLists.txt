configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/common/version.h @ONLY)

add_library(darkroom_common
  allocator.cpp
  image.cpp
  image_io.cpp
  temp_files.cpp
  image_codecs.cpp
  exr_parts.cpp
  exr_writer.cpp
  png_writer.cpp
  png_idat.cpp
  jpeg_writer.cpp
  partial_render.cpp
  synthetic_sky.cpp
)
target_include_directories(darkroom_common PUBLIC ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(darkroom_common
  PUBLIC TBB::tbb fmt::fmt
  PRIVATE darkroom_warnings OpenEXR::OpenEXR OpenEXR::OpenEXRCore Imath::Imath PNG::PNG ZLIB::ZLIB JPEG::JPEG
          ${CMAKE_DL_LIBS})
# Bit-identical results from every clone of a pixel kernel (common/simd.h): no FMA contraction.
target_compile_options(darkroom_common PRIVATE -ffp-contract=off)
# Linked into the OpenImageIO module below as well as into the programs.
set_target_properties(darkroom_common PROPERTIES POSITION_INDEPENDENT_CODE ON)

# OpenImageIO, loaded by image_codecs.cpp only when a file needs it (image_codecs.h says why).
# It lands in build/lib/, beside build/bin/ and build/tests/, where image_codecs.cpp looks for it.
# Only the entry point is exported; its copy of darkroom_common stays private.
add_library(darkroom_oiio MODULE oiio_codec.cpp)
target_link_libraries(darkroom_oiio PRIVATE darkroom_common darkroom_warnings PkgConfig::OIIO)
target_compile_options(darkroom_oiio PRIVATE -ffp-contract=off)
set_target_properties(darkroom_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# A soname (CMake gives modules none), so that dlopen("libdarkroom_oiio.so", RTLD_NOLOAD) finds it.
target_link_options(darkroom_oiio PRIVATE -Wl,--exclude-libs,ALL -Wl,-soname,libdarkroom_oiio.so)
