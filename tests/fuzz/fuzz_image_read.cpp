// Image reading through our code (common/image_io.cpp, exr_parts.cpp, oiio_codec.cpp): EXR
// through OpenEXR (part and channel plans, luminance/chroma, tiles), everything else through
// OpenImageIO. The file is named as a user would name it, by its first bytes (OpenImageIO picks
// its reader by the extension first; without one it tries every reader in turn, which made this
// target several times slower); bytes no format starts with get no extension. Each input is read
// as tonemap reads it (colour) and as exrmerge does (every channel); its last byte picks the
// part and view options.
#include "common/error.h"
#include "common/image_io.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

const char* name_for(std::string_view bytes) {
  auto starts = [&](std::string_view magic) { return bytes.substr(0, magic.size()) == magic; };
  if (starts("v/1\x01")) return "image.exr";
  if (starts("#?")) return "image.hdr";
  if (starts("PF") || starts("Pf")) return "image.pfm";
  if (starts("\x89PNG")) return "image.png";
  if (starts("II*") || starts("MM\0*")) return "image.tif";
  if (starts("\xff\xd8")) return "image.jpg";
  return "image";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  fuzz::clear_work_dir();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::string path = fuzz::write_file(name_for(bytes), bytes);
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
