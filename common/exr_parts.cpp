#include "common/exr_parts.h"

#include <ImfAttribute.h>
#include <ImfChannelList.h>
#include <ImfDoubleAttribute.h>
#include <ImfFloatAttribute.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfMultiView.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfInputPart.h>
#include <ImfTiledInputPart.h>
#include <ImfThreading.h>
#include <openexr.h>

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <map>
#include <set>
#include <thread>
#include <tuple>

#include <unistd.h>

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

std::string one_line(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  return text;
}

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string join(const std::vector<std::string>& list) {
  std::string text;
  for (const std::string& item : list) text += (text.empty() ? "" : ", ") + item;
  return text;
}

// The channel-name prefix of `view` in `part` ("" or "right."), or nullopt when the part does not
// hold that view. Follows ImfMultiView.h: the default (first) view's channels are unprefixed.
std::optional<std::string> view_prefix(const PartInfo& part, const std::string& view) {
  if (!part.views.empty()) {
    if (view.empty() || view == part.views.front()) return std::string();
    if (contains(part.views, view)) return view + ".";
    return std::nullopt;
  }
  if (view.empty() || view == part.view) return std::string();
  return std::nullopt;
}

std::string part_label(const std::vector<PartInfo>& parts, int index) {
  const std::string& name = parts[std::size_t(index)].name;
  return name.empty() ? fmt::format("part {}", index) : fmt::format("part {} '{}'", index, name);
}

// The header's scalar attributes, except those describing the encoding (see image_io.h).
Attributes header_attributes(const Imf::Header& header) {
  Attributes attributes;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (structural_exr_attribute(it.name())) continue;
    std::string name = it.name();
    for (const StandardExrAttribute& standard : standard_exr_attributes())
      if (name == standard.exr) name = standard.ours;
    const Imf::Attribute& a = it.attribute();
    if (auto* i = dynamic_cast<const Imf::IntAttribute*>(&a))
      attributes[name] = i->value();
    else if (auto* f = dynamic_cast<const Imf::FloatAttribute*>(&a))
      attributes[name] = f->value();
    else if (auto* d = dynamic_cast<const Imf::DoubleAttribute*>(&a))
      attributes[name] = d->value();
    else if (auto* t = dynamic_cast<const Imf::StringAttribute*>(&a))
      attributes[name] = t->value();
  }
  return attributes;
}

Window window_of(const Imath::Box2i& box) {
  return {box.min.x, box.min.y, box.max.x - box.min.x + 1, box.max.y - box.min.y + 1};
}

int reader_threads() {
  const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  // The pool is global; a file's own count cannot exceed it.
  if (Imf::globalThreadCount() < threads) Imf::setGlobalThreadCount(threads);
  return threads;
}

// Runs `read`, turning OpenEXR's exceptions and allocation failures into one-line user errors
// naming `path`.
template <typename Read>
Image translating_errors(const std::string& path, Read&& read) {
  try {
    return read();
  } catch (const UserError&) {
    throw;
  } catch (const std::bad_alloc&) {
    fail("cannot read {}: not enough memory for its pixels", path);
  } catch (const std::exception& e) {
    fail("cannot read {}: {}", path, one_line(e.what()));
  }
}

}  // namespace

const std::vector<StandardExrAttribute>& standard_exr_attributes() {
  static const std::vector<StandardExrAttribute> table = {
      {"owner", "Copyright", false},      {"comments", "ImageDescription", false},
      {"capDate", "DateTime", false},     {"expTime", "ExposureTime", true},
      {"aperture", "FNumber", true},      {"pixelAspectRatio", "PixelAspectRatio", true},
      {"xDensity", "XResolution", true}};
  return table;
}

bool structural_exr_attribute(const std::string& name) {
  static const std::set<std::string> structural = {
      "channels",   "compression", "dataWindow", "displayWindow", "lineOrder", "tiles",
      "chunkCount", "name",        "view",       "type",          "version",   "multiView"};
  return structural.count(name) > 0;
}

namespace {

// OpenEXR 3.1's C++ reader allocates each header attribute at the size the header claims before
// reading it: a 1.4 KB file (fuzz_exr_part) made tonemap and exrmerge take 1.9 GB and 7 s to
// say "early end of file". The C core of the same library checks every size against the file and
// reports each malformed item through its error handler (and may still succeed, leniently): the
// first report refuses the file before the C++ reader sees it. Strict header parsing, because the
// lenient parse gave up quietly on a 494-byte file (tests/fuzz/regressions/) whose string
// attribute claims 1.9 GB and reported nothing, while the C++ reader then allocated it; every
// valid EXR of ../shared/hdr (every compression, multipart, v1.7) passes the strict parse.
void check_exr_header(const std::string& path) {
  std::string first_error;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.user_data = &first_error;
  init.flags |= EXR_CONTEXT_FLAG_STRICT_HEADER;
  init.error_handler_fn = [](exr_const_context_t context, exr_result_t, const char* message) {
    void* user = nullptr;
    if (exr_get_user_data(context, &user) == EXR_ERR_SUCCESS && user) {
      auto& first = *static_cast<std::string*>(user);
      if (first.empty()) first = message ? message : "unknown error";
    }
  };
  exr_context_t context = nullptr;
  const exr_result_t result = exr_start_read(&context, path.c_str(), &init);
  if (context) exr_finish(&context);
  if (!first_error.empty())
    fail("cannot read {}: malformed EXR header: {}", path, one_line(first_error));
  if (result != EXR_ERR_SUCCESS)
    fail("cannot read {}: {}", path, exr_get_default_error_message(result));
}

}  // namespace

std::vector<PartInfo> exr_parts(const std::string& path) {
  check_exr_header(path);
  std::vector<PartInfo> parts;
  try {
    Imf::MultiPartInputFile file(path.c_str());
    for (int i = 0; i < file.parts(); ++i) {
      const Imf::Header& header = file.header(i);
      PartInfo part;
      if (header.hasName()) part.name = header.name();
      if (header.hasView()) part.view = header.view();
      if (Imf::hasMultiView(header)) part.views = Imf::multiView(header);
      part.deep = header.hasType() && Imf::isDeepData(header.type());
      for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
        part.channels.push_back(it.name());
        if (it.channel().xSampling != 1 || it.channel().ySampling != 1) part.subsampled = true;
      }
      parts.push_back(std::move(part));
    }
  } catch (const std::exception& e) {
    fail("cannot read {}: {}", path, one_line(e.what()));
  }
  if (parts.empty()) fail("cannot read {}: the EXR file has no parts", path);
  return parts;
}

std::optional<ChannelChoice> choose_colour_channels(const PartInfo& part, const std::string& view) {
  std::optional<std::string> prefix = view_prefix(part, view);
  if (!prefix) return std::nullopt;
  auto has = [&](const char* base) { return contains(part.channels, *prefix + base); };
  ChannelChoice choice;
  choice.layer = prefix->empty() ? "" : prefix->substr(0, prefix->size() - 1);
  const bool any_colour = has("R") || has("G") || has("B") || has("Y");
  if (has("RY") || has("BY") || (part.subsampled && any_colour)) {
    choice.source = ColourSource::ExrRgbaFile;
    return choice;
  }
  if (has("R") && has("G") && has("B")) {
    choice.channels = {*prefix + "R", *prefix + "G", *prefix + "B"};
  } else {
    // Luminance, or a single colour channel (WideFloatRange.exr holds only G): shown as grey,
    // which is what a one-channel image means; two of R, G, B is ambiguous and refused.
    const char* grey = has("Y") ? "Y" : nullptr;
    if (!grey) {
      int count = 0;
      for (const char* c : {"R", "G", "B"}) {
        if (has(c)) {
          grey = c;
          ++count;
        }
      }
      if (count != 1) return std::nullopt;
    }
    choice.source = ColourSource::Grey;
    choice.channels = {*prefix + grey};
  }
  if (has("A")) choice.channels.push_back(*prefix + "A");
  return choice;
}

int select_part(const std::string& path, const std::vector<PartInfo>& parts,
                const std::string& part, const std::string& view, bool require_colour) {
  const int count = int(parts.size());
  if (!part.empty()) {
    int index = -1;
    if (std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      index = part.size() <= 9 ? std::stoi(part) : count;
      if (index >= count)
        fail("cannot read {}: no part {} (the file has {} part{})", path, part, count,
             count == 1 ? "" : "s");
    } else {
      for (int i = 0; i < count && index < 0; ++i)
        if (parts[std::size_t(i)].name == part) index = i;
      if (index < 0) {
        std::vector<std::string> names;
        for (const PartInfo& p : parts) names.push_back(p.name.empty() ? "(unnamed)" : p.name);
        fail("cannot read {}: no part named '{}' (parts: {})", path, part, join(names));
      }
    }
    const PartInfo& chosen = parts[std::size_t(index)];
    if (!view_prefix(chosen, view))
      fail("cannot read {}: {} has no view '{}'", path, part_label(parts, index), view);
    if (require_colour && !choose_colour_channels(chosen, view))
      fail("cannot read {}: {} has no colour channels (R,G,B, Y, or a lone R, G or B); it has {}",
           path, part_label(parts, index), join(chosen.channels));
    return index;
  }
  for (int i = 0; i < count; ++i)
    if (choose_colour_channels(parts[std::size_t(i)], view)) return i;
  if (!view.empty()) {
    for (int i = 0; i < count; ++i)
      if (!require_colour && view_prefix(parts[std::size_t(i)], view)) return i;
    fail("cannot read {}: no part with colour channels in view '{}'", path, view);
  }
  if (!require_colour) return 0;
  if (count == 1)
    fail("cannot read {}: no colour channels (R,G,B, Y, or a lone R, G or B); it has {}", path,
         join(parts[0].channels));
  fail("cannot read {}: none of its {} parts has colour channels (R,G,B, Y, or a lone R, G or B)",
       path, count);
}

Image read_exr_rgba_file(const std::string& path, const std::string& layer) {
  return translating_errors(path, [&] {
    Imf::RgbaInputFile file(path.c_str(), layer, reader_threads());
    const Imath::Box2i data = file.dataWindow();
    const Imath::Box2i display = file.displayWindow();
    const int width = data.max.x - data.min.x + 1, height = data.max.y - data.min.y + 1;
    if (width <= 0 || height <= 0) fail("cannot read {}: empty data window", path);
    const bool alpha = (file.channels() & Imf::WRITE_A) != 0;
    check_pixel_budget(path, width, height, sizeof(Imf::Rgba) + (alpha ? 4 : 3) * sizeof(float));
    std::vector<Imf::Rgba> rgba(std::size_t(width) * std::size_t(height));
    // The frame buffer is addressed in data-window coordinates: shift the base so that pixel
    // (min.x, min.y) lands on rgba[0] (OpenEXR's documented idiom).
    file.setFrameBuffer(rgba.data() - data.min.x - std::ptrdiff_t(data.min.y) * width, 1,
                        std::size_t(width));
    file.readPixels(data.min.y, data.max.y);

    Image image = alpha ? Image::rgba(width, height) : Image::rgb(width, height);
    const int channels = image.channels;
    parallel_for_rows(height, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < width; ++x) {
          const Imf::Rgba& p = rgba[std::size_t(y) * width + x];
          float* out = image.pixel(x, y);
          out[0] = p.r, out[1] = p.g, out[2] = p.b;
          if (channels == 4) out[3] = p.a;
        }
    });
    image.data_window = window_of(data);
    image.display_window = window_of(display);

    image.attributes = header_attributes(file.header());
    return image;
  });
}

namespace {

// Every channel, colour first (see plan_read).
std::vector<std::string> colour_first(std::vector<std::string> names) {
  const auto layer = [](const std::string& name) {
    const std::size_t dot = name.rfind('.');
    return dot == std::string::npos ? std::string() : name.substr(0, dot);
  };
  const auto rank = [](const std::string& name) {
    static const std::vector<std::string> colour = {"R", "G", "B", "Y", "A"};
    const std::size_t dot = name.rfind('.');
    const std::string base = dot == std::string::npos ? name : name.substr(dot + 1);
    return std::find(colour.begin(), colour.end(), base) - colour.begin();
  };
  std::sort(names.begin(), names.end(), [&](const std::string& a, const std::string& b) {
    return std::make_tuple(layer(a), rank(a), a) < std::make_tuple(layer(b), rank(b), b);
  });
  return names;
}

}  // namespace

ReadPlan plan_read(const std::string& path, const std::vector<PartInfo>& parts,
                   const ReadOptions& options) {
  ReadPlan plan;
  plan.part = select_part(path, parts, options.part, options.view, !options.all_channels);
  const PartInfo& part = parts[std::size_t(plan.part)];
  if (part.deep) fail("cannot read {}: deep images are not supported", path);
  if (options.all_channels) {
    if (part.subsampled)
      fail("cannot read {}: subsampled channels cannot be read unconverted (all channels)", path);
    plan.file_channels = plan.image_channels = colour_first(part.channels);
    return plan;
  }
  const ChannelChoice choice = *choose_colour_channels(part, options.view);
  plan.source = choice.source;
  plan.layer = choice.layer;
  plan.file_channels = choice.channels;
  const bool grey = choice.source == ColourSource::Grey;
  plan.image_channels = {"R", "G", "B"};
  if (choice.channels.size() == (grey ? 2u : 4u)) plan.image_channels.push_back("A");
  return plan;
}

void check_pixel_budget(const std::string& path, int width, int height, double bytes_per_pixel) {
  // A header claiming gigapixels must be a UserError, not a bad_alloc deep in a vector.
  const double bytes = double(width) * double(height) * bytes_per_pixel;
  if (bytes > double(PTRDIFF_MAX) / 4) fail("cannot read {}: image too large ({} x {})", path, width, height);
  // More than the machine has would not fail at allocation (Linux overcommits) but later, as an
  // out-of-memory kill while the pixels are decoded: refuse it now, in one line.
  const double memory = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (memory > 0 && bytes > memory)
    fail("cannot read {}: {} x {} pixels need {:.1f} GB, more than this machine's {:.1f} GB of memory", path,
         width, height, bytes / 1e9, memory / 1e9);
}

Image unfilled_image(const std::string& path, int width, int height,
                     const std::vector<std::string>& channels) {
  check_pixel_budget(path, width, height, double(channels.size()) * sizeof(float));
  try {
    return Image(width, height, channels, Image::Unfilled{});
  } catch (const std::bad_alloc&) {
    fail("cannot read {}: not enough memory for {} x {} pixels", path, width, height);
  }
}

Image read_exr_channels(const std::string& path, const ReadPlan& plan) {
  assert(plan.source != ColourSource::ExrRgbaFile);
  const int part_index = plan.part;
  const std::vector<std::string>& names = plan.file_channels;
  const bool grey = plan.source == ColourSource::Grey;
  return translating_errors(path, [&] {
    Imf::MultiPartInputFile file(path.c_str(), reader_threads());
    const Imf::Header& header = file.header(part_index);
    const Imath::Box2i data = header.dataWindow();
    const Window data_window = window_of(data);
    if (data_window.width <= 0 || data_window.height <= 0) fail("cannot read {}: empty data window", path);
    Image image = unfilled_image(path, data_window.width, data_window.height, plan.image_channels);

    // Each file channel straight into its place in the interleaved pixels (OpenEXR converts half
    // and uint to float). The slices are addressed in data-window coordinates: the base is
    // shifted so that pixel (min.x, min.y) lands on the first pixel (OpenEXR's idiom).
    const std::size_t x_stride = std::size_t(image.channels) * sizeof(float);
    const std::size_t y_stride = x_stride * std::size_t(image.width);
    char* origin = reinterpret_cast<char*>(image.pixels.data()) -
                   std::ptrdiff_t(data.min.x) * std::ptrdiff_t(x_stride) -
                   std::ptrdiff_t(data.min.y) * std::ptrdiff_t(y_stride);
    Imf::FrameBuffer frame;
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::size_t channel = grey && i == 1 ? 3 : i;  // a grey image's alpha goes to A
      frame.insert(names[i], Imf::Slice(Imf::FLOAT, origin + channel * sizeof(float), x_stride, y_stride));
    }
    if (header.hasTileDescription()) {
      // Tile by tile, full-resolution level: OpenEXR decodes the tiles on its threads. (Read as
      // scanlines, a tiled part is converted a strip at a time: a 16.8-Mpx PIZ-tiled file took
      // 2.1–2.7 s so, against 1.6–2.0 s by tiles, both with glibc's default malloc policy.)
      Imf::TiledInputPart part(file, part_index);
      part.setFrameBuffer(frame);
      part.readTiles(0, part.numXTiles(0) - 1, 0, part.numYTiles(0) - 1, 0, 0);
    } else {
      Imf::InputPart part(file, part_index);
      part.setFrameBuffer(frame);
      part.readPixels(data.min.y, data.max.y);
    }

    if (grey) {
      parallel_for_rows(image.height, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
          for (int x = 0; x < image.width; ++x) {
            float* p = image.pixel(x, y);
            p[1] = p[2] = p[0];
          }
      });
    }
    image.data_window = data_window;
    image.display_window = window_of(header.displayWindow());
    image.attributes = header_attributes(header);
    return image;
  });
}

}  // namespace darkroom
