// Pieces shared by the operators. See operator.h.
#include "tonemap/operator.h"

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

void require_colour_image(const Image& image, std::string_view op) {
  const bool rgb = image.channels >= 3 && image.channel_names.size() == std::size_t(image.channels) &&
                   image.channel_names[0] == "R" && image.channel_names[1] == "G" && image.channel_names[2] == "B";
  const bool layout_ok = (image.channels == 3 || (image.channels == 4 && image.channel_names[3] == "A"));
  if (!rgb || !layout_ok) {
    std::string names;
    for (const std::string& n : image.channel_names) names += (names.empty() ? "" : ",") + n;
    fail("{}: needs channels R,G,B or R,G,B,A, got '{}'", op, names);
  }
  if (image.pixels.size() != image.pixel_count() * std::size_t(image.channels)) {
    fail("{}: image of {}x{} holds {} samples", op, image.width, image.height, image.pixels.size());
  }
}

void prepare_output(const Image& in, Image& out) {
  if (&out == &in) return;
  out.width = in.width;
  out.height = in.height;
  out.channels = in.channels;
  out.channel_names = in.channel_names;
  out.data_window = in.data_window;
  out.display_window = in.display_window;
  out.attributes = in.attributes;
  out.pixels.resize(in.pixels.size());
}

Image scale_colour(const Image& in, std::span<const float> ratio) {
  assert(ratio.size() == in.pixel_count());
  Image out;
  prepare_output(in, out);
  const int width = in.width, channels = in.channels;
  parallel_for_rows(in.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const std::size_t row = std::size_t(y) * width;
      scale_pixels(in.pixels.data() + row * channels, ratio.data() + row, out.pixels.data() + row * channels, width,
                   channels);
    }
  });
  return out;
}

}  // namespace darkroom
