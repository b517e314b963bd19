// The reference NL-means: every weight from its definition (nl_means.h), in double.
#include <cmath>

#include "common/parallel.h"
#include "renderer/denoise/nl_means.h"
#include "renderer/denoise/patch_distance.h"

namespace darkroom::denoise {

std::vector<Buffer> nl_means_exact(const std::vector<const Buffer*>& images, const Buffer& guide,
                                   const Buffer& variance, const NlMeansParams& params,
                                   const Buffer* usable) {
  const int w = guide.width, h = guide.height, channels = guide.channels;
  const int r = params.window_radius, group = params.channel_group;
  const double inv_k2 = 1.0 / (double(params.bandwidth) * params.bandwidth);
  std::vector<Buffer> out;
  for (const Buffer* image : images) out.emplace_back(w, h, image->channels);
  auto is_usable = [&](int x, int y) { return !usable || usable->at(x, y, 0) != 0.0f; };
  parallel_for_rows(h, [&](int y0, int y1) {
    for (int py = y0; py < y1; ++py) {
      for (int px = 0; px < w; ++px) {
        for (int c = 0; c < channels; ++c) {
          if (!is_usable(px, py)) {
            for (std::size_t i = 0; i < images.size(); ++i)
              out[i].at(px, py, c) = images[i]->at(px, py, c);
            continue;
          }
          const int c0 = c - c % group;  // the weights: this channel's group, averaged
          double weight_sum = 0;
          std::vector<double> sums(images.size(), 0.0);
          for (int qy = std::max(py - r, 0); qy <= std::min(py + r, h - 1); ++qy) {
            for (int qx = std::max(px - r, 0); qx <= std::min(px + r, w - 1); ++qx) {
              if (!is_usable(qx, qy)) continue;
              double d = 0;
              for (int k = c0; k < c0 + group; ++k)
                d += exact_patch_distance(guide, variance, k, px, py, qx, qy,
                                          params.patch_radius) / group;
              const double weight = std::exp(-std::max(d, 0.0) * inv_k2);
              weight_sum += weight;
              for (std::size_t i = 0; i < images.size(); ++i)
                sums[i] += weight * images[i]->at(qx, qy, c);
            }
          }
          // weight_sum >= 1: q = p has distance <= 0.
          for (std::size_t i = 0; i < images.size(); ++i)
            out[i].at(px, py, c) = float(sums[i] / weight_sum);
        }
      }
    }
  }, 1);
  return out;
}

}  // namespace darkroom::denoise
