// EXR output straight through OpenEXR (see image_codecs.h for why not through OpenImageIO): a
// scanline file with every channel of the image, half or float, the data and display windows,
// the chosen compression (and zip/dwa level), and the attributes with their types. Attributes
// under the names OpenImageIO gives EXR's standard ones (exr_parts.cpp reads them so) go back
// under the standard names and types: Copyright -> owner, ImageDescription -> comments, ...
#include <Imath/half.h>
#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfThreading.h>

#include <algorithm>
#include <map>
#include <thread>

#include "common/error.h"
#include "common/exr_parts.h"
#include "common/image_codecs.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

const std::map<std::string, Imf::Compression>& compressions() {
  static const std::map<std::string, Imf::Compression> by_name = {
      {"none", Imf::NO_COMPRESSION},     {"rle", Imf::RLE_COMPRESSION},
      {"zips", Imf::ZIPS_COMPRESSION},   {"zip", Imf::ZIP_COMPRESSION},
      {"piz", Imf::PIZ_COMPRESSION},     {"pxr24", Imf::PXR24_COMPRESSION},
      {"b44", Imf::B44_COMPRESSION},     {"b44a", Imf::B44A_COMPRESSION},
      {"dwaa", Imf::DWAA_COMPRESSION},   {"dwab", Imf::DWAB_COMPRESSION}};
  return by_name;
}

Imath::Box2i box_of(const Window& w) {
  return Imath::Box2i(Imath::V2i(w.x, w.y), Imath::V2i(w.x + w.width - 1, w.y + w.height - 1));
}

float as_float(const AttributeValue& value) {
  if (const auto* i = std::get_if<int>(&value)) return float(*i);
  if (const auto* f = std::get_if<float>(&value)) return *f;
  if (const auto* d = std::get_if<double>(&value)) return float(*d);
  return std::strtof(std::get<std::string>(value).c_str(), nullptr);
}

void put_attributes(Imf::Header& header, const Attributes& attributes) {
  for (const auto& [name, value] : attributes) {
    if (encoding_attribute(name) || structural_exr_attribute(name)) continue;
    const auto& table = standard_exr_attributes();
    // (The lambda takes `name` by an explicit capture: clang 14, the fuzz build's compiler,
    // cannot capture a structured binding.)
    const auto standard = std::find_if(
        table.begin(), table.end(),
        [&key = name](const StandardExrAttribute& a) { return key == a.ours; });
    if (standard != table.end()) {  // EXR's own name and fixed type, whatever ours holds
      if (standard->is_float)
        header.insert(standard->exr, Imf::FloatAttribute(as_float(value)));
      else
        header.insert(standard->exr, Imf::StringAttribute(attribute_text(value)));
    } else if (const auto* i = std::get_if<int>(&value)) {
      header.insert(name, Imf::IntAttribute(*i));
    } else if (const auto* f = std::get_if<float>(&value)) {
      header.insert(name, Imf::FloatAttribute(*f));
    } else if (const auto* d = std::get_if<double>(&value)) {
      header.insert(name, Imf::DoubleAttribute(*d));
    } else {
      header.insert(name, Imf::StringAttribute(std::get<std::string>(value)));
    }
  }
}

}  // namespace

bool exr_compression_known(const std::string& name) { return compressions().count(name) > 0; }

void write_exr(const std::string& temp, const std::string& path, const Image& image,
               const WriteOptions& options) {
  // An image assembled by hand may have left the display window empty: frame the data then.
  const Window data{image.data_window.x, image.data_window.y, image.width, image.height};
  const Window display = image.display_window.width > 0 && image.display_window.height > 0
                             ? image.display_window
                             : data;
  const std::string& text = options.exr_compression;
  const std::size_t colon = text.find(':');
  try {
    Imf::Header header(box_of(display), box_of(data));
    header.compression() = compressions().at(text.substr(0, colon));  // checked before
    if (colon != std::string::npos) {
      const int level = std::stoi(text.substr(colon + 1));
      if (header.compression() == Imf::ZIP_COMPRESSION || header.compression() == Imf::ZIPS_COMPRESSION)
        header.zipCompressionLevel() = level;
      else
        header.dwaCompressionLevel() = float(level);
    }
    put_attributes(header, image.attributes);

    const bool half = options.exr_pixel_type == ExrPixelType::Half;
    for (const std::string& name : image.channel_names) {
      if (header.channels().findChannel(name))
        fail("cannot write {}: channel {} appears twice", path, name);
      header.channels().insert(name, Imf::Channel(half ? Imf::HALF : Imf::FLOAT));
    }
    const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    if (Imf::globalThreadCount() < threads) Imf::setGlobalThreadCount(threads);
    Imf::OutputFile file(temp.c_str(), header, threads);
    // Slices are addressed in data-window coordinates: the base is shifted so that pixel
    // (data.x, first_row) lands on the buffer's first sample (OpenEXR's idiom).
    const auto frame_of = [&](const char* buffer, std::size_t sample_size, Imf::PixelType type,
                              int first_row) {
      const std::size_t x_stride = std::size_t(image.channels) * sample_size;
      const std::size_t y_stride = x_stride * std::size_t(image.width);
      const char* origin = buffer - std::ptrdiff_t(data.x) * std::ptrdiff_t(x_stride) -
                           std::ptrdiff_t(first_row) * std::ptrdiff_t(y_stride);
      Imf::FrameBuffer frame;
      for (int c = 0; c < image.channels; ++c)
        frame.insert(image.channel_names[std::size_t(c)],
                     Imf::Slice(type, const_cast<char*>(origin) + std::size_t(c) * sample_size,
                                x_stride, y_stride));
      return frame;
    };
    if (!half) {  // float: straight from the interleaved pixels
      file.setFrameBuffer(frame_of(reinterpret_cast<const char*>(image.pixels.data()),
                                   sizeof(float), Imf::FLOAT, data.y));
      file.writePixels(image.height);
    } else {
      // OpenEXR converts to the file's type on reading only: half samples come from us, rounded
      // to nearest even, a strip at a time (256 rows: a multiple of every compression's chunk).
      constexpr int kStripRows = 256;
      const std::size_t row_samples = std::size_t(image.width) * std::size_t(image.channels);
      std::vector<Imath::half> strip(std::size_t(std::min(kStripRows, image.height)) * row_samples);
      for (int y0 = 0; y0 < image.height; y0 += kStripRows) {
        const int rows = std::min(kStripRows, image.height - y0);
        parallel_for_rows(rows, [&](int r0, int r1) {
          const float* from = image.pixels.data() + std::size_t(y0 + r0) * row_samples;
          for (std::size_t i = 0; i < std::size_t(r1 - r0) * row_samples; ++i)
            strip[std::size_t(r0) * row_samples + i] = Imath::half(from[i]);
        });
        file.setFrameBuffer(frame_of(reinterpret_cast<const char*>(strip.data()),
                                     sizeof(Imath::half), Imf::HALF, data.y + y0));
        file.writePixels(rows);
      }
    }
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    std::string reason = e.what();
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    fail("cannot write {}: {}", path, reason);
  }
}

}  // namespace darkroom
