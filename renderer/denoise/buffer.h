// The denoiser's working image: planar float channels (channel c of pixel i at c * n + i), so
// that the filters' inner loops run over contiguous rows of one channel and vectorise.
#pragma once

#include <cassert>
#include <cstddef>
#include <vector>

namespace darkroom::denoise {

struct Buffer {
  int width = 0, height = 0, channels = 0;
  std::vector<float> values;

  Buffer() = default;
  Buffer(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), values(std::size_t(w) * h * c, fill) {}

  std::size_t pixel_count() const { return std::size_t(width) * std::size_t(height); }
  float* channel(int c) {
    assert(c >= 0 && c < channels);
    return values.data() + std::size_t(c) * pixel_count();
  }
  const float* channel(int c) const {
    assert(c >= 0 && c < channels);
    return values.data() + std::size_t(c) * pixel_count();
  }
  float& at(int x, int y, int c) { return channel(c)[std::size_t(y) * width + x]; }
  float at(int x, int y, int c) const { return channel(c)[std::size_t(y) * width + x]; }
};

}  // namespace darkroom::denoise
