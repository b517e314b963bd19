#include "renderer/denoise/outliers.h"

#include <algorithm>
#include <cmath>

#include "common/parallel.h"

namespace darkroom::denoise {

namespace {

float luminance(const Buffer& b, std::size_t i) {
  return 0.2126f * b.channel(0)[i] + 0.7152f * b.channel(1)[i] + 0.0722f * b.channel(2)[i];
}

// The variance of that luminance, for independent channels.
float luminance_variance(const Buffer& v, std::size_t i) {
  return 0.2126f * 0.2126f * v.channel(0)[i] + 0.7152f * 0.7152f * v.channel(1)[i] +
         0.0722f * 0.0722f * v.channel(2)[i];
}

float median(float* v, int n) {
  std::nth_element(v, v + n / 2, v + n);
  const float upper = v[n / 2];
  if (n % 2) return upper;
  return 0.5f * (upper + *std::max_element(v, v + n / 2));
}

}  // namespace

Buffer find_outliers(const Buffer& x, const Buffer& x_variance, const Buffer& y,
                     const Buffer& y_variance, const Buffer& usable, float threshold) {
  const int w = x.width, h = x.height;
  Buffer out(w, h, 1);
  parallel_for_rows(h, [&](int y0, int y1) {
    for (int py = y0; py < y1; ++py) {
      for (int px = 0; px < w; ++px) {
        const std::size_t p = std::size_t(py) * w + px;
        if (usable.channel(0)[p] == 0.0f) continue;
        float levels[8], error_sum = 0;
        int n = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int qx = px + dx, qy = py + dy;
            if ((dx == 0 && dy == 0) || qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
            const std::size_t q = std::size_t(qy) * w + qx;
            if (usable.channel(0)[q] == 0.0f) continue;
            error_sum += luminance_variance(x_variance, q) + luminance_variance(y_variance, q);
            levels[n] = luminance(x, q);
            ++n;
          }
        if (n < 3) continue;  // too few neighbours to call anything an outlier
        const float s = std::sqrt(error_sum / float(n));
        const float lx = luminance(x, p);
        if (lx - luminance(y, p) > threshold * s && lx - median(levels, n) > threshold * s)
          out.channel(0)[p] = 1.0f;
      }
    }
  });
  return out;
}

}  // namespace darkroom::denoise
