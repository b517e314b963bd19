#include "renderer/denoise/patch_distance.h"

#include <algorithm>

#include "common/simd.h"
#include "renderer/denoise/nl_means.h"

namespace darkroom::denoise {

DARKROOM_PIXEL_KERNEL
void patch_distances(const Buffer& guide, const Buffer& variance, int c0, int c1, int x0, int y0,
                     int tw, int th, int dx, int dy, int patch_radius, float* out,
                     PatchScratch& scratch) {
  const int w = guide.width, h = guide.height, f = patch_radius;
  // Where a patch pixel i counts: i and i + (dx, dy) both in the image.
  const int vx0 = std::max(0, -dx), vx1 = std::min(w, w - dx);
  const int vy0 = std::max(0, -dy), vy1 = std::min(h, h - dy);
  // The padded rectangle, in its own coordinates (pw x ph), cut to the valid region.
  const int pw = tw + 2 * f, ph = th + 2 * f;
  const int ax0 = std::max(x0 - f, vx0), ax1 = std::min(x0 + tw + f, vx1);
  const int ay0 = std::max(y0 - f, vy0), ay1 = std::min(y0 + th + f, vy1);
  scratch.terms.assign(std::size_t(pw) * ph, 0.0f);
  scratch.row_sums.resize(std::size_t(tw) * ph);
  float* terms = scratch.terms.data();
  float* row_sums = scratch.row_sums.data();
  const float channel_scale = 1.0f / float(c1 - c0);

  if (ax0 < ax1 && ay0 < ay1) {
    // In chunks of kChunk pixels, the last one moved back to end at ax1 (it recomputes what
    // the one before computed, the same way): no scalar remainder, which cost more than the
    // vector part on a tile's rows of 16 + 2f terms.
    constexpr int kChunk = 16;
    for (int y = ay0; y < ay1; ++y) {
      float* t = terms + std::size_t(y - (y0 - f)) * pw - (x0 - f);
      // Terms [x, x + n) of this row, every channel summed in order.
      auto chunk = [&](int x, int n) {
        for (int c = c0; c < c1; ++c) {
          const float* gp = guide.channel(c) + std::size_t(y) * w + x;
          const float* gq = guide.channel(c) + std::size_t(y + dy) * w + dx + x;
          const float* vp = variance.channel(c) + std::size_t(y) * w + x;
          const float* vq = variance.channel(c) + std::size_t(y + dy) * w + dx + x;
          float* tt = t + x;
          if (c == c0)
            for (int k = 0; k < n; ++k) tt[k] = patch_term<float>(gp[k], gq[k], vp[k], vq[k]);
          else
            for (int k = 0; k < n; ++k) tt[k] += patch_term<float>(gp[k], gq[k], vp[k], vq[k]);
        }
      };
      if (ax1 - ax0 < kChunk) {
        chunk(ax0, ax1 - ax0);
        continue;
      }
      for (int x = ax0;; x += kChunk) {
        const int start = std::min(x, ax1 - kChunk);
        chunk(start, kChunk);
        if (start == ax1 - kChunk) break;
      }
    }
    if (c1 - c0 > 1)
      for (float& t : scratch.terms) t *= channel_scale;
  }

  // Sums over the patch along x, then along y (terms outside the valid region are 0), with the
  // row innermost so that they vectorise; each sum adds its 2f + 1 terms in the same order.
  const int n = 2 * f + 1;
  for (int y = 0; y < ph; ++y) {
    const float* t = terms + std::size_t(y) * pw;
    float* s = row_sums + std::size_t(y) * tw;
    for (int x = 0; x < tw; ++x) s[x] = t[x];
    for (int k = 1; k < n; ++k)
      for (int x = 0; x < tw; ++x) s[x] += t[x + k];
  }
  for (int y = 0; y < th; ++y) {
    // Valid patch pixels of this row's centres along y: [py - f, py + f] within [vy0, vy1).
    const int py = y0 + y;
    const int cy = std::min(py + f + 1, vy1) - std::max(py - f, vy0);
    const bool row_inside = py >= vy0 && py < vy1;
    float* o = out + std::size_t(y) * tw;
    const float* first = row_sums + std::size_t(y) * tw;
    for (int x = 0; x < tw; ++x) o[x] = first[x];
    for (int k = 1; k < n; ++k) {
      const float* s = row_sums + std::size_t(y + k) * tw;
      for (int x = 0; x < tw; ++x) o[x] += s[x];
    }
    for (int x = 0; x < tw; ++x) {
      const int px = x0 + x;
      const int cx = std::min(px + f + 1, vx1) - std::max(px - f, vx0);
      const bool inside = row_inside && px >= vx0 && px < vx1;
      o[x] = inside ? o[x] / float(cx * cy) : kDistanceClamp;
    }
  }
}

double exact_patch_distance(const Buffer& guide, const Buffer& variance, int c, int px, int py,
                            int qx, int qy, int patch_radius) {
  const int w = guide.width, h = guide.height;
  double sum = 0;
  int count = 0;
  for (int ny = -patch_radius; ny <= patch_radius; ++ny) {
    for (int nx = -patch_radius; nx <= patch_radius; ++nx) {
      const int ax = px + nx, ay = py + ny, bx = qx + nx, by = qy + ny;
      if (ax < 0 || ay < 0 || ax >= w || ay >= h || bx < 0 || by < 0 || bx >= w || by >= h)
        continue;
      sum += patch_term<double>(guide.at(ax, ay, c), guide.at(bx, by, c), variance.at(ax, ay, c),
                                variance.at(bx, by, c));
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;  // p itself always has its own patch centre
}

}  // namespace darkroom::denoise
