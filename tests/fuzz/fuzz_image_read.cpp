// Image reading through our code (common/image_io.cpp, exr_parts.cpp, oiio_codec.cpp): EXR
// through OpenEXR (part and channel plans, luminance/chroma, tiles), everything else through
// OpenImageIO. The file is written without an extension, so OpenImageIO tries every reader,
// as it does for a misnamed file. Each input is read as tonemap reads it (colour) and as
// exrmerge does (every channel); its last byte picks the part and view options.
#include "common/error.h"
#include "common/image_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  const std::string path = fuzz::write_file("image", {reinterpret_cast<const char*>(data), size});
  ReadOptions colour;
  if (size > 0) {
    static const char* const kParts[] = {"", "", "0", "1", "rgba_left", "x"};
    static const char* const kViews[] = {"", "", "left", "right", "x"};
    colour.part = kParts[data[size - 1] % 6];
    colour.view = kViews[(data[size - 1] / 6) % 5];
  }
  ReadOptions all = colour;
  all.all_channels = true;
  for (const ReadOptions& options : {colour, all}) {
    try {
      read_image(path, options);
    } catch (const UserError&) {
    }
  }
  return 0;
}
