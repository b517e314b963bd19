# tests of common/: see tests/CMakeLists.txt for the helpers. OpenImageIO and OpenEXR are linked
# directly only to build test fixtures (multiview, mipmapped, luminance/chroma files) and to check
# read_image against OpenEXR's own reader; zlib to look inside written PNGs.
darkroom_add_gtest(common_unit_test LABELS unit
  SOURCES
    image_io_read_test.cpp
    image_io_formats_test.cpp
    image_io_write_test.cpp
    image_io_errors_test.cpp
    png_encoder_test.cpp
    jpeg_writer_test.cpp
    allocator_test.cpp
    partial_render_test.cpp
    temp_files_test.cpp
    synthetic_sky_test.cpp
  LIBS darkroom_common PkgConfig::OIIO OpenEXR::OpenEXR Imath::Imath ZLIB::ZLIB)
# Not linked to OpenImageIO: it checks that image_io loads OpenImageIO only when a format needs it.
darkroom_add_gtest(common_codecs_test LABELS unit
  SOURCES image_codecs_test.cpp
  LIBS darkroom_common OpenEXR::OpenEXR Imath::Imath)
