// Image reading and writing: OpenImageIO for every format, OpenEXR's own headers to choose the
// part and to convert luminance/chroma files (common/exr_parts.cpp), and a temporary-file-and-
// rename dance so that no reader ever sees half an image.
#include "common/image_io.h"

#include <ImfVersion.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <random>
#include <map>
#include <set>

#include "common/error.h"
#include "common/exr_parts.h"
#include "common/parallel.h"
#include "common/simd.h"

namespace darkroom {

namespace {

namespace fs = std::filesystem;

// OIIO's error text may hold one line per failed strip or scanline: the first says why.
std::string one_line(const std::string& text) {
  const std::size_t start = text.find_first_not_of("\n ");
  if (start == std::string::npos) return "unknown error";
  const std::size_t end = text.find('\n', start);
  std::string line = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
  if (end != std::string::npos && text.find_first_not_of("\n ", end) != std::string::npos)
    line += " (and more)";
  return line;
}

// ---- reading ------------------------------------------------------------------------------

// The cases OIIO reports poorly (or, for a FIFO, would block on) are answered before it runs.
void check_readable(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail("cannot read {}: no such file", path);
  if (fs::is_directory(status)) fail("cannot read {}: is a directory", path);
  if (!fs::is_regular_file(status)) fail("cannot read {}: not a regular file", path);
  if (fs::file_size(path, ec) == 0) fail("cannot read {}: empty file (0 bytes)", path);
  if (::access(path.c_str(), R_OK) != 0) fail("cannot read {}: {}", path, std::strerror(errno));
}

bool has_exr_magic(const std::string& path) {
  std::array<char, 4> magic{};
  FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  const bool ok = std::fread(magic.data(), 1, magic.size(), file) == magic.size();
  std::fclose(file);
  return ok && Imf::isImfMagic(magic.data());
}

// Attributes that describe the encoding rather than the picture; see image_io.h.
bool encoding_attribute(const std::string& name) {
  static const std::set<std::string> names = {"compression", "planarconfig", "name",     "view",
                                              "chunkCount",  "tiles",        "lineOrder"};
  static const std::array<const char*, 7> prefixes = {
      "oiio:", "openexr:", "tiff:", "png:", "jpeg:", "pnm:", "hdr:"};
  if (names.count(name)) return true;
  return std::any_of(prefixes.begin(), prefixes.end(),
                     [&](const char* p) { return name.rfind(p, 0) == 0; });
}

Attributes attributes_from_spec(const OIIO::ImageSpec& spec) {
  Attributes attributes;
  for (const OIIO::ParamValue& p : spec.extra_attribs) {
    const std::string name = p.name().string();
    const OIIO::TypeDesc type = p.type();
    if (encoding_attribute(name) || p.nvalues() != 1 || type.aggregate != OIIO::TypeDesc::SCALAR ||
        type.arraylen != 0)
      continue;
    switch (type.basetype) {
      case OIIO::TypeDesc::STRING:
        attributes[name] = p.get<OIIO::ustring>().string();
        break;
      case OIIO::TypeDesc::INT8:
      case OIIO::TypeDesc::UINT8:
      case OIIO::TypeDesc::INT16:
      case OIIO::TypeDesc::UINT16:
      case OIIO::TypeDesc::INT32:
        attributes[name] = p.get_int();
        break;
      case OIIO::TypeDesc::UINT32: {
        const unsigned value = p.get<unsigned>();
        if (value <= unsigned(INT_MAX))
          attributes[name] = int(value);
        else
          attributes[name] = double(value);
        break;
      }
      case OIIO::TypeDesc::HALF:
      case OIIO::TypeDesc::FLOAT:
        attributes[name] = p.get_float();
        break;
      case OIIO::TypeDesc::DOUBLE:
        attributes[name] = p.get<double>();
        break;
      default:
        break;  // 64-bit ints, pointers: not header metadata we can carry
    }
  }
  return attributes;
}

// One OIIO subimage per PartInfo, for formats other than EXR (multi-page TIFF, mostly).
std::vector<PartInfo> oiio_parts(OIIO::ImageInput& in) {
  std::vector<PartInfo> parts;
  for (int i = 0; in.seek_subimage(i, 0); ++i) {
    const OIIO::ImageSpec& spec = in.spec();
    PartInfo part;
    part.name = spec.get_string_attribute("oiio:subimagename");
    part.channels = spec.channelnames;
    part.deep = spec.deep;
    parts.push_back(std::move(part));
  }
  in.geterror();  // clears the error of seeking past the last subimage (TIFF reports one)
  return parts;
}

// Reads `names` (output channel i from file channel names[i], or every channel when empty) of
// subimage `subimage`; `grey` copies channel 0 into channels 1 and 2 of the result.
Image read_oiio_pixels(const std::string& path, OIIO::ImageInput& in, int subimage,
                       const std::vector<std::string>& names, bool grey) {
  if (!in.seek_subimage(subimage, 0))
    fail("cannot read {}: cannot open part {}: {}", path, subimage, one_line(in.geterror()));
  const OIIO::ImageSpec spec = in.spec();
  if (spec.deep) fail("cannot read {}: deep images are not supported", path);
  if (spec.depth > 1) fail("cannot read {}: volume images are not supported", path);
  if (spec.width <= 0 || spec.height <= 0) fail("cannot read {}: empty image", path);

  std::vector<int> source;  // file channel index of each wanted channel
  std::vector<std::string> out_names;
  if (names.empty()) {
    for (int c = 0; c < spec.nchannels; ++c) source.push_back(c);
    out_names = spec.channelnames;
  } else {
    for (const std::string& name : names) {
      const int c = spec.channelindex(name);
      if (c < 0) fail("cannot read {}: channel {} is missing", path, name);
      source.push_back(c);
    }
    out_names = colour_channel_names(names, grey);
  }

  Image image = unfilled_image(path, spec.width, spec.height, out_names);  // read_image writes all

  const int lo = *std::min_element(source.begin(), source.end());
  const int hi = *std::max_element(source.begin(), source.end()) + 1;
  // Direct: file channels lo.. land on output channels 0.. in order (grey alpha goes to 3).
  bool direct = !(grey && source.size() == 2);
  for (std::size_t i = 0; i < source.size(); ++i) direct = direct && source[i] == lo + int(i);
  const OIIO::stride_t out_stride = OIIO::stride_t(image.channels * sizeof(float));
  bool ok;
  if (direct) {
    ok = in.read_image(subimage, 0, lo, hi, OIIO::TypeFloat, image.pixels.data(), out_stride);
  } else {
    const int span = hi - lo;
    std::vector<float> buffer(image.pixel_count() * std::size_t(span));
    ok = in.read_image(subimage, 0, lo, hi, OIIO::TypeFloat, buffer.data());
    const std::size_t wanted = source.size();
    parallel_for_rows(image.height, [&](int y0, int y1) {
      for (std::size_t p = std::size_t(y0) * image.width; p < std::size_t(y1) * image.width; ++p)
        for (std::size_t i = 0; i < wanted; ++i)
          image.pixels[p * image.channels + (grey && i == 1 ? 3 : i)] =
              buffer[p * span + std::size_t(source[i] - lo)];
    });
  }
  // OIIO may fill the rest of a truncated file with zeros and still report success (TIFF does);
  // an error message left behind means the pixels are not all there.
  const std::string error = in.geterror();
  if (!ok || !error.empty()) fail("cannot read {}: {}", path, one_line(error));
  if (grey) {
    parallel_for_rows(image.height, [&](int y0, int y1) {
      for (std::size_t p = std::size_t(y0) * image.width; p < std::size_t(y1) * image.width; ++p)
        image.pixels[p * image.channels + 1] = image.pixels[p * image.channels + 2] =
            image.pixels[p * image.channels];
    });
  }
  image.data_window = {spec.x, spec.y, spec.width, spec.height};
  image.display_window = spec.full_width > 0 && spec.full_height > 0
                             ? Window{spec.full_x, spec.full_y, spec.full_width, spec.full_height}
                             : image.data_window;
  image.attributes = attributes_from_spec(spec);
  return image;
}

std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string reason = one_line(OIIO::geterror());
    if (reason.find("could not find a format reader") != std::string::npos)
      reason = "not an image file (no reader recognises it)";
    fail("cannot read {}: {}", path, reason);
  }
  return in;
}

}  // namespace

Image read_image(const std::string& path, const ReadOptions& options) {
  check_readable(path);
  std::vector<PartInfo> parts;
  std::unique_ptr<OIIO::ImageInput> in;
  const bool exr = has_exr_magic(path);
  if (exr) {
    // OpenEXR reads the part headers even of files OIIO 2.4 refuses (subsampled chroma).
    parts = exr_parts(path);
  } else {
    in = open_input(path);
    parts = oiio_parts(*in);
  }
  const int index = select_part(path, parts, options.part, options.view, !options.all_channels);
  const PartInfo& part = parts[std::size_t(index)];
  if (part.deep) fail("cannot read {}: deep images are not supported", path);

  std::vector<std::string> names;  // empty: every channel
  bool grey = false;
  if (options.all_channels) {
    if (part.subsampled)
      fail("cannot read {}: subsampled channels cannot be read unconverted (all channels)", path);
  } else {
    const ChannelChoice choice = *choose_colour_channels(part, options.view);
    if (choice.source == ColourSource::ExrRgbaFile) {
      // RgbaInputFile reads the first part only; this holds for every luminance/chroma file we
      // know of (they predate multipart EXR).
      if (index != 0)
        fail("cannot read {}: luminance/chroma channels are only supported in the first part",
             path);
      return read_exr_rgba_file(path, choice.layer);
    }
    names = choice.channels;
    grey = choice.source == ColourSource::Grey;
    if (exr) return read_exr_channels(path, index, names, grey);
  }
  if (!in) in = open_input(path);
  Image image = read_oiio_pixels(path, *in, index, names, grey);
  if (!in->close()) fail("cannot read {}: {}", path, one_line(in->geterror()));
  return image;
}

// ---- writing ------------------------------------------------------------------------------

namespace {

enum class Format { Exr, Png, Tiff, Jpeg, Hdr, Pfm };

Format format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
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

// libpng's PNG_FILTER_* mask for a filter name (what OIIO's "png:filter" passes to
// png_set_filter), or -1 for an unknown name.
int png_filter_mask(const std::string& name) {
  static const std::map<std::string, int> masks = {{"none", 0x08}, {"sub", 0x10},   {"up", 0x20},
                                                   {"avg", 0x40},  {"paeth", 0x80}, {"adaptive", 0xf8}};
  const auto it = masks.find(name);
  return it == masks.end() ? -1 : it->second;
}

void check_options(const std::string& path, Format format, const WriteOptions& options) {
  if ((format == Format::Png || format == Format::Tiff) && options.bits != 8 && options.bits != 16)
    fail("cannot write {}: {} bits per channel (use 8 or 16)", path, options.bits);
  if (format == Format::Jpeg && (options.jpeg_quality < 1 || options.jpeg_quality > 100))
    fail("cannot write {}: JPEG quality {} (use 1..100)", path, options.jpeg_quality);
  if (format == Format::Png && (options.png_level < 0 || options.png_level > 9))
    fail("cannot write {}: PNG compression level {} (use 0..9)", path, options.png_level);
  if (format == Format::Png && png_filter_mask(options.png_filter) < 0)
    fail("cannot write {}: unknown PNG filter '{}' (use none, sub, up, avg, paeth or adaptive)", path,
         options.png_filter);
  const std::string& space = options.colour_space;
  if (!space.empty() && space != "sRGB" && space != "linear" &&
      !(space.rfind("GammaCorrected", 0) == 0 && space.size() > 14 &&
        std::strtod(space.c_str() + 14, nullptr) > 0))
    fail("cannot write {}: unknown colour space '{}' (sRGB, linear or GammaCorrected<g>)", path,
         space);
  if (format == Format::Exr) {
    static const std::set<std::string> known = {"none",  "rle", "zips", "zip",  "piz",
                                                "pxr24", "b44", "b44a", "dwaa", "dwab"};
    static const std::set<std::string> with_level = {"zips", "zip", "dwaa", "dwab"};
    const std::string& text = options.exr_compression;
    const std::size_t colon = text.find(':');
    const std::string name = text.substr(0, colon);
    bool ok = known.count(name) > 0;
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

void put_attributes(OIIO::ImageSpec& spec, const Attributes& attributes, Format format) {
  std::string listing;  // TIFF and JPEG: every attribute as name=value in ImageDescription
  for (const auto& [name, value] : attributes) {
    if (encoding_attribute(name)) continue;
    if (name != "ImageDescription") listing += fmt::format("\n{}={}", name, attribute_text(value));
    if (format == Format::Png) {
      // OIIO's PNG writer stores string attributes as text chunks and drops numeric ones.
      spec.attribute(name, attribute_text(value));
    } else if (const double* d = std::get_if<double>(&value)) {
      spec.attribute(name, OIIO::TypeDesc::DOUBLE, d);  // ImageSpec has no double overload
    } else {
      const std::string& key = name;  // structured bindings cannot be captured in C++20
      std::visit(
          [&](const auto& v) {
            if constexpr (!std::is_same_v<std::decay_t<decltype(v)>, double>)
              spec.attribute(key, v);
          },
          value);
    }
  }
  if ((format == Format::Tiff || format == Format::Jpeg) && !listing.empty()) {
    std::string description = spec.get_string_attribute("ImageDescription");
    spec.attribute("ImageDescription",
                   description.empty() ? listing.substr(1) : description + listing);
  }
}

// The channels a format stores: EXR all of them; the others R, G, B and, where the format holds
// alpha, A.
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

// Integer codes of rows [y0, y1) of `channels`, packed, row y at codes + (y − first)·width·n:
// round(v · max) clamped to [0, max], ties away from zero, NaN to 0 — the rule OIIO applies when
// it converts floats itself.
template <typename Code>
DARKROOM_PIXEL_KERNEL void quantize_rows(const Image& image, const std::vector<int>& channels, int first, int y0,
                                         int y1, Code* codes) {
  constexpr float kMax = float(std::numeric_limits<Code>::max());
  const std::size_t n = channels.size(), width = std::size_t(image.width);
  const std::size_t stride = std::size_t(image.channels);
  const bool rgb = n == 3 && stride == 3 && channels[0] == 0 && channels[1] == 1 && channels[2] == 2;
  for (int y = y0; y < y1; ++y) {
    const float* src = image.pixels.data() + std::size_t(y) * width * stride;
    Code* dst = codes + std::size_t(y - first) * width * n;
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

void write_oiio(const std::string& temp, const std::string& path, const Image& image, Format format,
                const WriteOptions& options) {
  const std::vector<int> channels = channels_to_write(path, image, format);
  const int n = int(channels.size());
  OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT;
  if (format == Format::Exr && options.exr_pixel_type == ExrPixelType::Half)
    type = OIIO::TypeDesc::HALF;
  if (format == Format::Png || format == Format::Tiff)
    type = options.bits == 16 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
  if (format == Format::Jpeg) type = OIIO::TypeDesc::UINT8;

  OIIO::ImageSpec spec(image.width, image.height, n, type);
  spec.channelnames.clear();
  for (int c : channels) spec.channelnames.push_back(image.channel_names[std::size_t(c)]);
  spec.alpha_channel = -1;
  for (int i = 0; i < n; ++i)
    if (spec.channelnames[std::size_t(i)] == "A") spec.alpha_channel = i;
  put_attributes(spec, image.attributes, format);
  if (format == Format::Exr) {
    spec.x = image.data_window.x;
    spec.y = image.data_window.y;
    // An image assembled by hand may have left the display window empty: frame the data then.
    const Window full = image.display_window.width > 0 && image.display_window.height > 0
                            ? image.display_window
                            : Window{spec.x, spec.y, image.width, image.height};
    spec.full_x = full.x;
    spec.full_y = full.y;
    spec.full_width = full.width;
    spec.full_height = full.height;
    spec.attribute("compression", options.exr_compression);
  }
  if (!options.colour_space.empty()) spec.attribute("oiio:ColorSpace", options.colour_space);
  if (format == Format::Tiff) spec.attribute("compression", "zip");
  if (format == Format::Png) {
    spec.attribute("png:compressionLevel", options.png_level);
    spec.attribute("png:filter", png_filter_mask(options.png_filter));
  }
  if (format == Format::Jpeg)
    spec.attribute("compression", fmt::format("jpeg:{}", options.jpeg_quality));
  if (spec.alpha_channel >= 0 && (format == Format::Png || format == Format::Tiff))
    spec.attribute("oiio:UnassociatedAlpha", 1);  // colour is straight already (see image_io.h)

  auto out = OIIO::ImageOutput::create(temp);
  if (!out) fail("cannot write {}: {}", path, one_line(OIIO::geterror()));
  // Integer formats get their codes from quantize_rows, in parallel, a strip of rows at a time:
  // handing OIIO floats would convert them on one thread (a quarter of a second per 16 Mpx), and
  // codes for the whole image would be fresh memory (~70 ms to fault in 48 MB on our VMs). Float
  // formats take the channels in place when they are the first n of each pixel, else gathered.
  bool prefix = true;
  for (int i = 0; i < n; ++i) prefix = prefix && channels[std::size_t(i)] == i;
  bool ok = out->open(temp, spec);
  if (type == OIIO::TypeDesc::UINT8 || type == OIIO::TypeDesc::UINT16) {
    const bool wide = type == OIIO::TypeDesc::UINT16;
    constexpr int kStripRows = 64;
    const std::size_t strip_samples = std::size_t(kStripRows) * std::size_t(image.width) * std::size_t(n);
    std::vector<std::uint8_t> codes8(wide ? 0 : strip_samples);
    std::vector<std::uint16_t> codes16(wide ? strip_samples : 0);
    for (int y0 = 0; ok && y0 < image.height; y0 += kStripRows) {
      const int rows = std::min(kStripRows, image.height - y0);
      parallel_for_rows(rows, [&](int r0, int r1) {
        if (wide)
          quantize_rows(image, channels, y0, y0 + r0, y0 + r1, codes16.data());
        else
          quantize_rows(image, channels, y0, y0 + r0, y0 + r1, codes8.data());
      }, /*grain=*/4);
      const void* strip = wide ? static_cast<const void*>(codes16.data()) : codes8.data();
      ok = out->write_scanlines(y0, y0 + rows, 0, type, strip);
    }
  } else if (ok) {
    std::vector<float> gathered;
    const float* data = image.pixels.data();
    OIIO::stride_t stride = OIIO::stride_t(image.channels * sizeof(float));
    if (!prefix) {
      gathered.resize(image.pixel_count() * std::size_t(n));
      for (std::size_t p = 0; p < image.pixel_count(); ++p)
        for (int i = 0; i < n; ++i)
          gathered[p * n + i] =
              image.pixels[p * image.channels + std::size_t(channels[std::size_t(i)])];
      data = gathered.data();
      stride = OIIO::stride_t(n * sizeof(float));
    }
    ok = out->write_image(OIIO::TypeFloat, data, stride);
  }
  const bool closed = out->close();
  if (!ok || !closed) fail("cannot write {}: {}", path, one_line(out->geterror()));
  out.reset();  // some writers (tiled EXR) finish the file only when destroyed
  std::error_code ec;
  if (fs::file_size(temp, ec) == 0 || ec) fail("cannot write {}: nothing was written", path);
}

// OIIO 2.4 reads PFM but cannot write it (its PNM writer has no float mode), and no other Debian
// library does: the format is a three-line header and raw little-endian floats, bottom row first.
void write_pfm(const std::string& temp, const std::string& path, const Image& image) {
  const std::vector<int> channels = channels_to_write(path, image, Format::Pfm);
  static_assert(std::endian::native == std::endian::little, "PFM scale -1 means little-endian");
  FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) fail("cannot write {}: {}", path, std::strerror(errno));
  bool ok = std::fprintf(file, "PF\n%d %d\n-1.0\n", image.width, image.height) > 0;
  std::vector<float> row(std::size_t(image.width) * 3);
  for (int y = image.height - 1; ok && y >= 0; --y) {
    for (int x = 0; x < image.width; ++x)
      for (int i = 0; i < 3; ++i)
        row[std::size_t(x) * 3 + i] = image.at(x, y, channels[std::size_t(i)]);
    ok = std::fwrite(row.data(), sizeof(float), row.size(), file) == row.size();
  }
  const int saved = errno;
  ok = (std::fclose(file) == 0) && ok;
  if (!ok) fail("cannot write {}: {}", path, std::strerror(saved ? saved : errno));
}

// A uniquely named file next to the target, removed again unless it was renamed into place.
class TempFile {
 public:
  TempFile(const std::string& path) {
    const fs::path target(path);
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      fail("cannot write {}: folder {} does not exist", path, folder.string());
    if (fs::is_directory(target, ec)) fail("cannot write {}: is a directory", path);
    // Keep the extension so that OIIO picks the format; cap the name below NAME_MAX.
    const std::string name = target.filename().string().substr(0, 150);
    std::random_device random;
    for (int attempt = 0; attempt < 16; ++attempt) {
      const fs::path candidate = folder / fmt::format(".{}.tmp-{}-{:08x}{}", name, ::getpid(),
                                                      random(), target.extension().string());
      const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd >= 0) {
        ::close(fd);
        path_ = candidate.string();
        return;
      }
      if (errno != EEXIST) fail("cannot write {}: {}", path, std::strerror(errno));
    }
    fail("cannot write {}: cannot create a temporary file in {}", path, folder.string());
  }
  ~TempFile() {
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  std::string path_;
};

}  // namespace

void write_image(const std::string& path, const Image& image, const WriteOptions& options) {
  if (image.empty()) fail("cannot write {}: the image is empty", path);
  assert(image.channels == int(image.channel_names.size()));
  assert(image.pixels.size() == image.pixel_count() * std::size_t(image.channels));
  const Format format = format_of(path);
  check_options(path, format, options);
  TempFile temp(path);
  if (format == Format::Pfm)
    write_pfm(temp.path(), path, image);
  else
    write_oiio(temp.path(), path, image, format, options);
  if (std::rename(temp.path().c_str(), path.c_str()) != 0)
    fail("cannot write {}: {}", path, std::strerror(errno));
  temp.release();
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace darkroom
