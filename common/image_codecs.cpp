#include "common/image_codecs.h"

#include <dlfcn.h>

#include <algorithm>
#include <cassert>
#include <array>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <set>

#include <cerrno>
#include <cstring>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"

namespace darkroom {

Format format_of(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".exr") return Format::Exr;
  if (ext == ".png") return Format::Png;
  if (ext == ".tif" || ext == ".tiff") return Format::Tiff;
  if (ext == ".jpg" || ext == ".jpeg") return Format::Jpeg;
  if (ext == ".hdr") return Format::Hdr;
  if (ext == ".pfm") return Format::Pfm;
  fail("cannot write {}: unknown format '{}' (use .exr, .png, .tif, .jpg, .hdr or .pfm)", path,
       ext);
}

int png_filter_mask(const std::string& name) {
  static const std::map<std::string, int> masks = {{"none", 0x08}, {"sub", 0x10},   {"up", 0x20},
                                                   {"avg", 0x40},  {"paeth", 0x80}, {"adaptive", 0xf8},
                                                   {"sampled", 0xc0}};
  const auto it = masks.find(name);
  return it == masks.end() ? -1 : it->second;
}

std::optional<PngStrategy> png_strategy(const std::string& name) {
  if (name == "sampled") return PngStrategy::sampled;
  if (name == "rle") return PngStrategy::rle;
  if (name == "filtered") return PngStrategy::filtered;
  return std::nullopt;
}

void check_write_options(const std::string& path, Format format, const WriteOptions& options) {
  if ((format == Format::Png || format == Format::Tiff) && options.bits != 8 && options.bits != 16)
    fail("cannot write {}: {} bits per channel (use 8 or 16)", path, options.bits);
  if (format == Format::Jpeg && (options.jpeg_quality < 1 || options.jpeg_quality > 100))
    fail("cannot write {}: JPEG quality {} (use 1..100)", path, options.jpeg_quality);
  if (format == Format::Png && (options.png_level < 0 || options.png_level > 9))
    fail("cannot write {}: PNG compression level {} (use 0..9)", path, options.png_level);
  if (format == Format::Png && png_filter_mask(options.png_filter) < 0)
    fail("cannot write {}: unknown PNG filter '{}' (use sampled, none, sub, up, avg, paeth or adaptive)", path,
         options.png_filter);
  if (format == Format::Png && !png_strategy(options.png_strategy))
    fail("cannot write {}: unknown PNG strategy '{}' (use sampled, rle or filtered)", path,
         options.png_strategy);
  const std::string& space = options.colour_space;
  if (!space.empty() && space != "sRGB" && space != "linear" &&
      !(space.rfind("GammaCorrected", 0) == 0 && space.size() > 14 &&
        std::strtod(space.c_str() + 14, nullptr) > 0))
    fail("cannot write {}: unknown colour space '{}' (sRGB, linear or GammaCorrected<g>)", path,
         space);
  if (format == Format::Exr) {
    static const std::set<std::string> with_level = {"zips", "zip", "dwaa", "dwab"};
    const std::string& text = options.exr_compression;
    const std::size_t colon = text.find(':');
    const std::string name = text.substr(0, colon);
    bool ok = exr_compression_known(name);
    if (ok && colon != std::string::npos) {
      const std::string level = text.substr(colon + 1);
      ok = with_level.count(name) && !level.empty() && level.size() < 7 &&
           std::all_of(level.begin(), level.end(), [](char c) { return c >= '0' && c <= '9'; });
    }
    if (!ok)
      fail(
          "cannot write {}: unknown EXR compression '{}' (none, rle, zips, zip, piz, pxr24, b44, "
          "b44a, dwaa, dwab; zip/zips/dwaa/dwab take ':LEVEL')",
          path, text);
  }
}

bool encoding_attribute(const std::string& name) {
  static const std::set<std::string> names = {"compression", "planarconfig", "name",     "view",
                                              "chunkCount",  "tiles",        "lineOrder"};
  static const std::array<const char*, 7> prefixes = {
      "oiio:", "openexr:", "tiff:", "png:", "jpeg:", "pnm:", "hdr:"};
  if (names.count(name)) return true;
  return std::any_of(prefixes.begin(), prefixes.end(),
                     [&](const char* p) { return name.rfind(p, 0) == 0; });
}

std::string attribute_text(const AttributeValue& value) {
  return std::visit(
      [](const auto& v) -> std::string {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>)
          return v;
        else
          return fmt::format("{}", v);  // shortest text that reads back to the same number
      },
      value);
}

std::string description_with_attributes(const Attributes& attributes) {
  std::string listing;
  for (const auto& [name, value] : attributes)
    if (!encoding_attribute(name) && name != "ImageDescription")
      listing += fmt::format("\n{}={}", name, attribute_text(value));
  const auto description = attributes.find("ImageDescription");
  std::string text = description == attributes.end() ? "" : attribute_text(description->second);
  if (text.empty()) return listing.empty() ? listing : listing.substr(1);
  return text + listing;
}

std::vector<int> channels_to_write(const std::string& path, const Image& image, Format format) {
  std::vector<int> channels;
  if (format == Format::Exr) {
    for (int c = 0; c < image.channels; ++c) channels.push_back(c);
    return channels;
  }
  for (const char* name : {"R", "G", "B"}) {
    const int c = image.channel_index(name);
    if (c < 0)
      fail("cannot write {}: the image has no {} channel (this format needs R, G, B)", path, name);
    channels.push_back(c);
  }
  const int alpha = image.channel_index("A");
  if (alpha >= 0 && (format == Format::Png || format == Format::Tiff)) channels.push_back(alpha);
  return channels;
}

namespace {

template <typename Code>
DARKROOM_PIXEL_KERNEL void quantize_rows_of(const Image& image, const std::vector<int>& channels, int y0, int y1,
                                            Code* codes) {
  constexpr float kMax = float(std::numeric_limits<Code>::max());
  const std::size_t n = channels.size(), width = std::size_t(image.width);
  const std::size_t stride = std::size_t(image.channels);
  const bool rgb = n == 3 && stride == 3 && channels[0] == 0 && channels[1] == 1 && channels[2] == 2;
  for (int y = y0; y < y1; ++y) {
    const float* src = image.pixels.data() + std::size_t(y) * width * stride;
    Code* dst = codes + std::size_t(y - y0) * width * n;
    const auto code = [](float v) {
      const float scaled = v * kMax + 0.5f;  // v >= 0 here; NaN fails both tests below
      const float clamped = scaled > 0.0f ? (scaled < kMax ? scaled : kMax) : 0.0f;
      return Code(clamped);
    };
    if (rgb) {  // the common case, one contiguous run: vectorises
      for (std::size_t i = 0; i < width * 3; ++i) dst[i] = code(src[i]);
    } else {
      for (std::size_t x = 0; x < width; ++x)
        for (std::size_t i = 0; i < n; ++i) dst[x * n + i] = code(src[x * stride + std::size_t(channels[i])]);
    }
  }
}

template <typename Code>
bool emit_strips_of(const Image& image, const std::vector<int>& channels, const CodeStripSink& emit) {
  constexpr int kStripRows = 64;
  const int bits = int(sizeof(Code)) * 8;
  const std::size_t row_samples = std::size_t(image.width) * channels.size();
  std::vector<Code> codes(std::size_t(kStripRows) * row_samples);
  for (int y0 = 0; y0 < image.height; y0 += kStripRows) {
    const int rows = std::min(kStripRows, image.height - y0);
    parallel_for_rows(rows, [&](int r0, int r1) {
      quantize_rows(image, channels, bits, y0 + r0, y0 + r1, codes.data() + std::size_t(r0) * row_samples);
    }, /*grain=*/4);
    if (!emit(y0, rows, codes.data())) return false;
  }
  return true;
}

}  // namespace

void quantize_rows(const Image& image, const std::vector<int>& channels, int bits, int y0, int y1,
                   void* codes) {
  assert(bits == 8 || bits == 16);
  if (bits == 16)
    quantize_rows_of(image, channels, y0, y1, static_cast<std::uint16_t*>(codes));
  else
    quantize_rows_of(image, channels, y0, y1, static_cast<std::uint8_t*>(codes));
}

bool emit_code_strips(const Image& image, const std::vector<int>& channels, int bits,
                      const CodeStripSink& emit) {
  assert(bits == 8 || bits == 16);
  return bits == 16 ? emit_strips_of<std::uint16_t>(image, channels, emit)
                    : emit_strips_of<std::uint8_t>(image, channels, emit);
}

// ---- the OpenImageIO module ---------------------------------------------------------------

const OiioCodec& oiio_codec(const char* verb, const std::string& path) {
  static constexpr const char* kModule = "libdarkroom_oiio.so";
  static std::mutex mutex;
  static const OiioCodec* codec = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (!codec) {
    // Beside the programs: build/lib/ for build/bin/ and build/tests/ (see CMakeLists.txt). Then
    // the loader's own search (LD_LIBRARY_PATH, system folders). Not RUNPATH: AddressSanitizer's
    // dlopen interceptor makes the loader look at its RUNPATH instead of the caller's.
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::string beside = (exe.parent_path().parent_path() / "lib" / kModule).string();
    const bool built = !ec && std::filesystem::exists(beside, ec);
    // (When the build's module is there but does not load, its own error is the one to report.)
    void* module = ::dlopen(built ? beside.c_str() : kModule, RTLD_NOW | RTLD_LOCAL);
    if (!module)
      fail("cannot {} {}: this format needs OpenImageIO, whose module did not load ({})", verb,
           path, ::dlerror());
    using Entry = const OiioCodec* (*)();
    const auto entry = reinterpret_cast<Entry>(::dlsym(module, "darkroom_oiio_codec"));
    if (!entry) fail("cannot {} {}: {} has no entry point", verb, path, kModule);
    codec = entry();
  }
  return *codec;
}

void close_written_file(std::FILE*& file, const std::string& path) {
  const bool ok = std::fflush(file) == 0 && !std::ferror(file);
  const int saved = errno;
  const bool closed = std::fclose(file) == 0;
  file = nullptr;
  if (!ok || !closed) fail("cannot write {}: {}", path, std::strerror(ok ? errno : saved));
}

}  // namespace darkroom
