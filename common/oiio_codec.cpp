// The OpenImageIO half of image_io, built as its own shared library (libdarkroom_oiio.so) and
// loaded on first use (image_codecs.h says why): reading every format but EXR, and writing TIFF
// and Radiance .hdr.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cassert>
#include <climits>
#include <filesystem>

#include "common/error.h"
#include "common/exr_parts.h"
#include "common/image_codecs.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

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

// Reads the plan's channels of subimage plan.part (a Grey plan copies channel 0 into 1 and 2).
Image read_oiio_pixels(const std::string& path, OIIO::ImageInput& in, const ReadPlan& plan) {
  const int subimage = plan.part;
  const bool grey = plan.source == ColourSource::Grey;
  if (!in.seek_subimage(subimage, 0))
    fail("cannot read {}: cannot open part {}: {}", path, subimage, one_line(in.geterror()));
  const OIIO::ImageSpec spec = in.spec();
  if (spec.deep) fail("cannot read {}: deep images are not supported", path);
  if (spec.depth > 1) fail("cannot read {}: volume images are not supported", path);
  if (spec.width <= 0 || spec.height <= 0) fail("cannot read {}: empty image", path);

  std::vector<int> source;  // file channel index of each wanted channel
  for (const std::string& name : plan.file_channels) {
    const int c = spec.channelindex(name);
    if (c < 0) fail("cannot read {}: channel {} is missing", path, name);
    source.push_back(c);
  }
  Image image = unfilled_image(path, spec.width, spec.height, plan.image_channels);  // all written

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
  // How the file stored its samples, for callers that decode them (the renderer's 8-bit textures
  // are sRGB unless the file says linear). Encoding attributes: never written back.
  if (spec.format.basetype == OIIO::TypeDesc::UINT8 || spec.format.basetype == OIIO::TypeDesc::UINT16)
    image.attributes[kBitsPerSampleAttribute] = int(spec.format.size() * 8);
  if (const std::string space = spec.get_string_attribute("oiio:ColorSpace"); !space.empty())
    image.attributes[kColourSpaceAttribute] = space;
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

void put_attributes(OIIO::ImageSpec& spec, const Attributes& attributes, Format format) {
  for (const auto& [name, value] : attributes) {
    if (encoding_attribute(name)) continue;
    if (const double* d = std::get_if<double>(&value)) {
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
  // TIFF: every attribute as name=value in ImageDescription as well.
  if (format == Format::Tiff) {
    const std::string description = description_with_attributes(attributes);
    if (!description.empty()) spec.attribute("ImageDescription", description);
  }
}

// TIFF (zip-compressed, 8 or 16 bits) and Radiance .hdr (float RGB).
void write_oiio(const std::string& temp, const std::string& path, const Image& image, Format format,
                const WriteOptions& options) {
  assert(format == Format::Tiff || format == Format::Hdr);
  const std::vector<int> channels = channels_to_write(path, image, format);
  const int n = int(channels.size());
  const int bits = format == Format::Tiff ? options.bits : 0;
  const OIIO::TypeDesc type = bits == 16  ? OIIO::TypeDesc::UINT16
                              : bits == 8 ? OIIO::TypeDesc::UINT8
                                          : OIIO::TypeDesc::FLOAT;

  OIIO::ImageSpec spec(image.width, image.height, n, type);
  spec.channelnames.clear();
  for (int c : channels) spec.channelnames.push_back(image.channel_names[std::size_t(c)]);
  spec.alpha_channel = -1;
  for (int i = 0; i < n; ++i)
    if (spec.channelnames[std::size_t(i)] == "A") spec.alpha_channel = i;
  put_attributes(spec, image.attributes, format);
  if (!options.colour_space.empty()) spec.attribute("oiio:ColorSpace", options.colour_space);
  if (format == Format::Tiff) spec.attribute("compression", "zip");
  if (spec.alpha_channel >= 0) spec.attribute("oiio:UnassociatedAlpha", 1);  // straight already

  auto out = OIIO::ImageOutput::create(temp);
  if (!out) fail("cannot write {}: {}", path, one_line(OIIO::geterror()));
  bool ok = out->open(temp, spec);
  if (ok && bits > 0) {
    // Our codes, not OIIO's conversion: it would convert the floats on one thread (a quarter of
    // a second per 16 Mpx).
    ok = emit_code_strips(image, channels, bits, [&](int y0, int rows, const void* codes) {
      return out->write_scanlines(y0, y0 + rows, 0, type, codes);
    });
  } else if (ok) {  // .hdr: R, G, B in place when they lead each pixel, else gathered
    bool prefix = true;
    for (int i = 0; i < n; ++i) prefix = prefix && channels[std::size_t(i)] == i;
    std::vector<float> gathered;
    if (!prefix) {
      gathered.resize(image.pixel_count() * std::size_t(n));
      for (std::size_t p = 0; p < image.pixel_count(); ++p)
        for (int i = 0; i < n; ++i)
          gathered[p * n + i] = image.pixels[p * image.channels + std::size_t(channels[std::size_t(i)])];
    }
    ok = prefix ? out->write_image(OIIO::TypeFloat, image.pixels.data(),
                                   OIIO::stride_t(image.channels * sizeof(float)))
                : out->write_image(OIIO::TypeFloat, gathered.data());
  }
  const bool closed = out->close();
  if (!ok || !closed) fail("cannot write {}: {}", path, one_line(out->geterror()));
  out.reset();
  std::error_code ec;
  if (std::filesystem::file_size(temp, ec) == 0 || ec)
    fail("cannot write {}: nothing was written", path);
}

Image read_oiio(const std::string& path, const ReadOptions& options) {
  std::unique_ptr<OIIO::ImageInput> in = open_input(path);
  const ReadPlan plan = plan_read(path, oiio_parts(*in), options);
  if (plan.source == ColourSource::ExrRgbaFile)
    fail("cannot read {}: luminance/chroma channels (Y, RY, BY) are only supported in EXR files", path);
  Image image = read_oiio_pixels(path, *in, plan);
  if (!in->close()) fail("cannot read {}: {}", path, one_line(in->geterror()));
  return image;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const OiioCodec* darkroom_oiio_codec() {
  static const OiioCodec codec{read_oiio, write_oiio};
  return &codec;
}

}  // namespace darkroom
