// PNG output straight through libpng (see image_codecs.h for why not through OpenImageIO).
// The image data is filtered and deflated on every core (png_idat.h); libpng writes the other
// chunks, and, with PngEncoder::libpng, the image data too, on one thread: the reference.
// What it writes, matching what OpenImageIO's PNG writer wrote before it: 8- or 16-bit RGB or RGBA
// (straight alpha), the chosen zlib level and row filter, an sRGB chunk (with its gAMA and cHRM
// fallbacks) or a gAMA chunk for the colour-space tag, and one text chunk per attribute (tEXt;
// iTXt for text outside Latin-1's ASCII part). ImageDescription, Artist and DocumentName go under
// PNG's own keywords (Description, Author, Title), which readers show and OpenImageIO maps back.
#include <png.h>
#include <zlib.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "common/error.h"
#include "common/image_codecs.h"
#include "common/png_idat.h"

namespace darkroom {

namespace {

// libpng reports errors by calling this, which must not return: the message is kept and control
// goes back to the setjmp of the step that failed (png_step).
[[noreturn]] void on_png_error(png_structp png, png_const_charp message) {
  auto* error = static_cast<std::string*>(png_get_error_ptr(png));
  *error = message ? message : "unknown libpng error";
  png_longjmp(png, 1);
}

void on_png_warning(png_structp, png_const_charp) {}  // e.g. a text keyword it had to drop

// Runs `step` (libpng calls only: a longjmp out of it must skip no destructor), false when libpng
// raised an error on the way.
template <typename Step>
bool png_step(png_structp png, Step&& step) {
  if (setjmp(png_jmpbuf(png))) return false;
  step();
  return true;
}

// PNG keywords: 1..79 Latin-1 characters, no leading, trailing or double spaces. Ours are ASCII.
bool valid_keyword(const std::string& key) {
  if (key.empty() || key.size() > 79 || key.front() == ' ' || key.back() == ' ' ||
      key.find("  ") != std::string::npos)
    return false;
  for (unsigned char c : key)
    if (c < 32 || c > 126) return false;
  return true;
}

bool ascii(const std::string& text) {
  for (unsigned char c : text)
    if (c > 126 || (c < 32 && c != '\n' && c != '\t')) return false;
  return true;
}

// Owns libpng's structures and the open file; the destructor releases them on every path.
class PngFile {
 public:
  PngFile(const std::string& temp, const std::string& path) : path_(path) {
    file_ = std::fopen(temp.c_str(), "wb");
    if (!file_) fail("cannot write {}: {}", path, std::strerror(errno));
    png_ = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error_, on_png_error, on_png_warning);
    if (png_) info_ = png_create_info_struct(png_);
    if (!png_ || !info_) fail("cannot write {}: not enough memory for libpng", path);
  }
  ~PngFile() {
    png_destroy_write_struct(&png_, &info_);
    if (file_) std::fclose(file_);
  }
  PngFile(const PngFile&) = delete;
  PngFile& operator=(const PngFile&) = delete;

  png_structp png() const { return png_; }
  png_infop info() const { return info_; }
  FILE* file() const { return file_; }
  [[noreturn]] void fail_with_error() const { fail("cannot write {}: {}", path_, error_); }
  // Closes the file; UserError when the data did not reach it (a full disk shows up here).
  void close() { close_written_file(file_, path_); }

 private:
  std::string path_;
  std::string error_;
  FILE* file_ = nullptr;
  png_structp png_ = nullptr;
  png_infop info_ = nullptr;
};

}  // namespace

void write_png(const std::string& temp, const std::string& path, const Image& image,
               const WriteOptions& options, PngEncoder encoder, int segment_rows) {
  const std::vector<int> channels = channels_to_write(path, image, Format::Png);
  const int n = int(channels.size());
  PngFile out(temp, path);

  // Text chunks: the strings must outlive png_write_info, so they are gathered first.
  static const std::map<std::string, std::string> png_keywords = {
      {"ImageDescription", "Description"}, {"Artist", "Author"}, {"DocumentName", "Title"}};
  std::vector<std::pair<std::string, std::string>> texts;
  for (const auto& [name, value] : image.attributes) {
    if (encoding_attribute(name)) continue;
    const auto keyword = png_keywords.find(name);
    const std::string key = keyword == png_keywords.end() ? name : keyword->second;
    if (valid_keyword(key)) texts.emplace_back(key, attribute_text(value));
  }
  std::vector<png_text> chunks(texts.size());
  for (std::size_t i = 0; i < texts.size(); ++i) {
    png_text& chunk = chunks[i];
    std::memset(&chunk, 0, sizeof chunk);
    chunk.compression = ascii(texts[i].second) ? PNG_TEXT_COMPRESSION_NONE : PNG_ITXT_COMPRESSION_NONE;
    chunk.key = texts[i].first.data();
    chunk.text = texts[i].second.data();
    chunk.text_length = texts[i].second.size();
  }

  const int bits = options.bits;
  const std::string& space = options.colour_space;
  const bool header_ok = png_step(out.png(), [&] {
    png_init_io(out.png(), out.file());
    png_set_IHDR(out.png(), out.info(), png_uint_32(image.width), png_uint_32(image.height), bits,
                 n == 4 ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(out.png(), options.png_level);
    png_set_filter(out.png(), PNG_FILTER_TYPE_BASE, png_filter_mask(options.png_filter));
    // libpng's own strategy (Z_FILTERED for filtered rows) stands for filtered and sampled.
    if (*png_strategy(options.png_strategy) == PngStrategy::rle)
      png_set_compression_strategy(out.png(), Z_RLE);
    if (space == "sRGB")
      png_set_sRGB_gAMA_and_cHRM(out.png(), out.info(), PNG_sRGB_INTENT_PERCEPTUAL);
    else if (space == "linear")
      png_set_gAMA(out.png(), out.info(), 1.0);
    else if (!space.empty())  // "GammaCorrected<g>", checked by check_write_options
      png_set_gAMA(out.png(), out.info(), 1.0 / std::strtod(space.c_str() + 14, nullptr));
    if (!chunks.empty()) png_set_text(out.png(), out.info(), chunks.data(), int(chunks.size()));
    png_write_info(out.png(), out.info());
  });
  if (!header_ok) out.fail_with_error();

  bool ok;
  if (encoder == PngEncoder::parallel) {
    PngIdatSettings settings;
    settings.bits = bits;
    settings.level = options.png_level;
    settings.strategy = *png_strategy(options.png_strategy);
    settings.filter_mask = png_filter_mask(options.png_filter);
    settings.sampled_filter = options.png_filter == "sampled";
    settings.segment_rows = segment_rows;
    // Our zlib stream, one IDAT chunk per segment; then IEND. (png_write_end would refuse: libpng
    // did not write the IDATs itself, and there is nothing else to put after them.)
    const auto chunk = [&](const char* name, const unsigned char* bytes, std::size_t size) {
      return png_step(out.png(), [&] {
        png_write_chunk(out.png(), reinterpret_cast<png_const_bytep>(name), bytes, size);
      });
    };
    ok = encode_png_idat(image, channels, settings, [&](const unsigned char* bytes, std::size_t size) {
      return chunk("IDAT", bytes, size);
    });
    ok = ok && chunk("IEND", nullptr, 0);
  } else {
    if (bits == 16) png_set_swap(out.png());  // PNG stores 16-bit samples big-endian
    const std::size_t row_bytes = std::size_t(image.width) * std::size_t(n) * std::size_t(bits / 8);
    std::vector<png_bytep> rows;
    ok = emit_code_strips(image, channels, bits, [&](int, int count, const void* codes) {
      rows.resize(std::size_t(count));
      auto* bytes = static_cast<png_bytep>(const_cast<void*>(codes));  // libpng only reads rows
      for (int r = 0; r < count; ++r) rows[std::size_t(r)] = bytes + std::size_t(r) * row_bytes;
      return png_step(out.png(), [&] { png_write_rows(out.png(), rows.data(), png_uint_32(count)); });
    });
    ok = ok && png_step(out.png(), [&] { png_write_end(out.png(), nullptr); });
  }
  if (!ok) out.fail_with_error();
  out.close();
}

}  // namespace darkroom
