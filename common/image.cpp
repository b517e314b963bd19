#include "common/image.h"

#include <algorithm>

namespace darkroom {

Image::Image(int width_, int height_, std::vector<std::string> names)
    : width(width_),
      height(height_),
      channels(int(names.size())),
      channel_names(std::move(names)),
      pixels(std::size_t(width_) * std::size_t(height_) * channel_names.size(), 0.0f),  // zeroed
      data_window{0, 0, width_, height_},
      display_window{0, 0, width_, height_} {
  assert(width_ >= 0 && height_ >= 0);
}

Image::Image(int width_, int height_, std::vector<std::string> names, Unfilled)
    : width(width_),
      height(height_),
      channels(int(names.size())),
      channel_names(std::move(names)),
      data_window{0, 0, width_, height_},
      display_window{0, 0, width_, height_} {
  assert(width_ >= 0 && height_ >= 0);
  pixels.resize(std::size_t(width_) * std::size_t(height_) * channel_names.size());  // unwritten: plane_buffer.h
}

int Image::channel_index(const std::string& name) const {
  auto it = std::find(channel_names.begin(), channel_names.end(), name);
  return it == channel_names.end() ? -1 : int(it - channel_names.begin());
}

Image crop(const Image& image, const Window& region) {
  assert(region.x >= 0 && region.y >= 0 && region.x + region.width <= image.width &&
         region.y + region.height <= image.height);
  Image out(region.width, region.height, image.channel_names, Image::Unfilled{});
  const std::size_t row = std::size_t(region.width) * std::size_t(image.channels);
  for (int y = 0; y < region.height; ++y)
    std::copy_n(image.pixel(region.x, region.y + y), row, out.pixel(0, y));
  return out;
}

}  // namespace darkroom
