// The fast NL-means: tiles of kTile x kTile centres; per tile, per offset, the patch distances of
// the whole tile at once (patch_distance.h), then one vectorised pass adding the weighted
// neighbours. Each output pixel is computed by its own tile alone, so the result does not depend
// on the thread count.
#include <algorithm>
#include <cassert>
#include <cmath>

#include "common/parallel.h"
#include "common/simd.h"
#include "renderer/denoise/nl_means.h"
#include "renderer/denoise/patch_distance.h"
#include "tonemap/fast_math.h"

namespace darkroom::denoise {

namespace {

constexpr int kTile = 32;
constexpr float kLog2e = 1.44269504f;

struct TileJob {
  const std::vector<const Buffer*>& images;
  const Buffer& guide;
  const Buffer& variance;
  const Buffer* usable;
  const NlMeansParams& params;
  std::vector<Buffer>& out;
};

// Adds every image's neighbours at (dx, dy), weighted, to the tile's sums: the weights of a
// row first, then one pass per image (both vectorise over the row).
DARKROOM_PIXEL_KERNEL
void accumulate_offset(const float* distances, const float* usable, const float* const* sources,
                       float* const* sums, float* weight_sums, float* weights, int count, int tw,
                       int row_begin, int row_end, int x_begin, int x_end, int w, int dx, int dy,
                       float scale) {
  for (int y = row_begin; y < row_end; ++y) {
    const float* d = distances + std::size_t(y) * tw;
    float* ws = weight_sums + std::size_t(y) * tw;
    // q = tile pixel (x, y) + (dx, dy); the callers' pointers are shifted to the tile's origin.
    const std::size_t q_row = std::size_t(y + dy) * w + std::size_t(dx);
    const float* u = usable ? usable + q_row : nullptr;
    for (int x = x_begin; x < x_end; ++x) {
      weights[x] = fast::exp2(-std::max(d[x], 0.0f) * scale);
      if (u) weights[x] *= u[x];
      ws[x] += weights[x];
    }
    for (int i = 0; i < count; ++i) {
      const float* src = sources[i] + q_row;
      float* sum = sums[i] + std::size_t(y) * tw;
      for (int x = x_begin; x < x_end; ++x) sum[x] += weights[x] * src[x];
    }
  }
}

void filter_tile(const TileJob& job, int tile_x, int tile_y, PatchScratch& scratch) {
  const Buffer& guide = job.guide;
  const int w = guide.width, h = guide.height, r = job.params.window_radius;
  const int x0 = tile_x * kTile, y0 = tile_y * kTile;
  const int tw = std::min(kTile, w - x0), th = std::min(kTile, h - y0);
  const std::size_t n = std::size_t(tw) * th;
  const int images = int(job.images.size());
  const float scale = kLog2e / (job.params.bandwidth * job.params.bandwidth);
  const int group = job.params.channel_group;
  const int sources = images * group;  // every image's channels of one group
  std::vector<float> distances(n), weight_sums(n), sums(n * sources), weights(kTile);
  std::vector<float*> sum_ptrs(sources);
  std::vector<const float*> source_ptrs(sources);

  for (int c0 = 0; c0 < guide.channels; c0 += group) {
    std::fill(weight_sums.begin(), weight_sums.end(), 0.0f);
    std::fill(sums.begin(), sums.end(), 0.0f);
    for (int i = 0; i < images; ++i)
      for (int k = 0; k < group; ++k) {
        const int s = i * group + k;
        sum_ptrs[s] = sums.data() + std::size_t(s) * n;
        // Tile coordinates: source (x, y) + shift is image pixel (x0 + x, y0 + y) + shift.
        source_ptrs[s] = job.images[i]->channel(c0 + k) + std::size_t(y0) * w + x0;
      }
    const float* usable = job.usable ? job.usable->channel(0) + std::size_t(y0) * w + x0 : nullptr;
    for (int dy = -r; dy <= r; ++dy) {
      const int row_begin = std::max(0, -dy - y0), row_end = std::min(th, h - dy - y0);
      if (row_begin >= row_end) continue;
      for (int dx = -r; dx <= r; ++dx) {
        const int x_begin = std::max(0, -dx - x0), x_end = std::min(tw, w - dx - x0);
        if (x_begin >= x_end) continue;
        patch_distances(guide, job.variance, c0, c0 + group, x0, y0, tw, th, dx, dy,
                        job.params.patch_radius, distances.data(), scratch);
        accumulate_offset(distances.data(), usable, source_ptrs.data(), sum_ptrs.data(),
                          weight_sums.data(), weights.data(), sources, tw, row_begin, row_end,
                          x_begin, x_end, w, dx, dy, scale);
      }
    }
    for (int y = 0; y < th; ++y) {
      for (int x = 0; x < tw; ++x) {
        const std::size_t t = std::size_t(y) * tw + x;
        const std::size_t p = std::size_t(y0 + y) * w + (x0 + x);
        const bool keep = job.usable && job.usable->channel(0)[p] == 0.0f;
        for (int i = 0; i < images; ++i)
          for (int k = 0; k < group; ++k)
            job.out[i].channel(c0 + k)[p] =
                keep ? job.images[i]->channel(c0 + k)[p]
                     : sums[std::size_t(i * group + k) * n + t] / weight_sums[t];
      }
    }
  }
}

}  // namespace

std::vector<Buffer> nl_means(const std::vector<const Buffer*>& images, const Buffer& guide,
                             const Buffer& variance, const NlMeansParams& params,
                             const Buffer* usable) {
  assert(params.channel_group >= 1 && guide.channels % params.channel_group == 0);
  std::vector<Buffer> out;
  for (const Buffer* image : images) out.emplace_back(guide.width, guide.height, image->channels);
  const int tiles_x = (guide.width + kTile - 1) / kTile;
  const int tiles_y = (guide.height + kTile - 1) / kTile;
  const TileJob job{images, guide, variance, usable, params, out};
  parallel_for_rows(
      tiles_x * tiles_y,
      [&](int begin, int end) {
        PatchScratch scratch;
        for (int t = begin; t < end; ++t) filter_tile(job, t % tiles_x, t / tiles_x, scratch);
      },
      1);
  return out;
}

}  // namespace darkroom::denoise
