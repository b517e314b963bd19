// The fast collaborative regression (regression.h), over tiles of 16 x 16 centres.
//
// Per tile: the patch distances of its centres at every offset of the window (one 16 x 16 plane
// per offset, shared by every bandwidth); then per tile row — 16 centres, one per SIMD lane —
// the normal equations of each bandwidth summed over the offsets, solved by a Cholesky
// factorisation run in the 16 lanes at once, and the fit's predictions of its whole window added,
// weighted, to the tile's own output buffer (the tile plus the window's reach). A last pass adds
// the buffers that cover each pixel, in tile order, and divides by the weights. Every sum is
// taken in an order fixed by the image's geometry alone: the result does not depend on the thread
// count. Inputs are copied once into planes padded by the window (zeros; 0 = unusable outside
// the image), so that every 16-lane load at an offset stays inside.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "common/parallel.h"
#include "common/simd.h"
#include "renderer/denoise/patch_distance.h"
#include "renderer/denoise/regression.h"

namespace darkroom::denoise {

namespace {

constexpr int kLanes = 16;  // one tile row
constexpr float kLog2e = 1.44269504f;

// Planes of an image padded by `left`/`top` pixels before and enough after for 16-lane rows.
struct Padded {
  int left = 0, top = 0, stride = 0, rows = 0, channels = 0;
  std::vector<float> values;
  Padded(int w, int h, int c, int pad)
      : left(pad), top(pad), stride(w + 2 * pad + kLanes), rows(h + 2 * pad + 1), channels(c),
        values(std::size_t(stride) * rows * c, 0.0f) {}
  float* at(int c, int x, int y) {
    return values.data() + (std::size_t(c) * rows + std::size_t(y + top)) * stride + (x + left);
  }
  const float* at(int c, int x, int y) const {
    return values.data() + (std::size_t(c) * rows + std::size_t(y + top)) * stride + (x + left);
  }
  void copy_from(const Buffer& b) {
    for (int c = 0; c < b.channels; ++c)
      for (int y = 0; y < b.height; ++y)
        std::memcpy(at(c, 0, y), b.channel(c) + std::size_t(y) * b.width,
                    sizeof(float) * std::size_t(b.width));
  }
};

struct Job {
  const RegressionInput& in;
  const RegressionParams& params;
  int w, h, r, bands, tiles_x, tiles_y;
  Padded colour, features, usable;
  std::vector<float> scales;  // per bandwidth: log2(e) / k^2
  // Per tile: (16 + 2r)^2 pixels x per bandwidth {weighted R, G, B sums, weight sum}.
  int reach = 0;  // 16 + 2r
  std::vector<std::vector<float>> tile_sums;
  float* sums(int tile, int band, int channel) {
    return tile_sums[tile].data() + (std::size_t(band) * 4 + channel) * reach * reach;
  }
};

struct Scratch {
  PatchScratch patch;
  std::vector<float> distances;  // fit: one 16 x 16 plane per offset; gather: one plane
  std::vector<float> row;        // fit: one tile row of every plane, offset after offset
  std::vector<float> weights;    // fit: that row's weights at one bandwidth, offset after offset
};

// One tile row: 16 lanes of floats (GCC/Clang vector extension), so that every step of the fit
// is one vector operation whatever the compiler's cost model decides (measured: GCC 12 left
// the normal equations' loops over plain arrays scalar).
using Lanes = float __attribute__((vector_size(kLanes * sizeof(float))));
using LaneInts = std::int32_t __attribute__((vector_size(kLanes * sizeof(float))));

[[gnu::always_inline]] inline Lanes load(const float* p) {
  Lanes v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
[[gnu::always_inline]] inline void store(float* p, Lanes v) { std::memcpy(p, &v, sizeof v); }
[[gnu::always_inline]] inline Lanes splat(float f) { return Lanes{} + f; }

// fast::exp2 (tonemap/fast_math.h) on 16 lanes, step for step.
[[gnu::always_inline]] inline Lanes exp2_lanes(Lanes y) {
  y = y < -126.0f ? splat(-126.0f) : y;
  y = y > 127.0f ? splat(127.0f) : y;
  const Lanes half = y >= 0.0f ? splat(0.5f) : splat(-0.5f);
  const LaneInts n = __builtin_convertvector(y + half, LaneInts);
  const Lanes t = (y - __builtin_convertvector(n, Lanes)) * 0.693147181f;
  const Lanes p =
      1.0f + t * (1.0f + t * (0.5f + t * (1.0f / 6 + t * (1.0f / 24 + t * (1.0f / 120 +
                                                                           t * (1.0f / 720 + t * (1.0f / 5040)))))));
  return p * reinterpret_cast<const Lanes&>(static_cast<const LaneInts&>((n + 127) << 23));
}

// The NL-means weight of a distance at bandwidth scale log2(e) / k^2.
[[gnu::always_inline]] inline Lanes weight_of(Lanes distance, float scale) {
  return exp2_lanes((distance > 0.0f ? distance : splat(0.0f)) * -scale);
}

// Cholesky solve of 16 symmetric systems (one per lane): a (lower triangle, row-major d x d)
// times beta = rhs (d x 3). Overwrites a with its factor and rhs with beta.
template <int D>
[[gnu::always_inline]] inline void solve_lanes(Lanes (&a)[D][D], Lanes (&rhs)[D][3]) {
  for (int j = 0; j < D; ++j) {
    Lanes diag = a[j][j];
    for (int k = 0; k < j; ++k) diag -= a[j][k] * a[j][k];
    diag = diag > 1e-30f ? diag : splat(1e-30f);
    Lanes root;
    for (int l = 0; l < kLanes; ++l) root[l] = std::sqrt(diag[l]);
    a[j][j] = root;
    const Lanes inv = 1.0f / root;
    for (int i = j + 1; i < D; ++i) {
      Lanes v = a[i][j];
      for (int k = 0; k < j; ++k) v -= a[i][k] * a[j][k];
      a[i][j] = v * inv;
    }
  }
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < D; ++i) {  // L z = rhs
      Lanes v = rhs[i][c];
      for (int k = 0; k < i; ++k) v -= a[i][k] * rhs[k][c];
      rhs[i][c] = v / a[i][i];
    }
    for (int i = D - 1; i >= 0; --i) {  // L^T beta = z
      Lanes v = rhs[i][c];
      for (int k = i + 1; k < D; ++k) v -= a[k][i] * rhs[k][c];
      rhs[i][c] = v / a[i][i];
    }
  }
}

template <int NF>
DARKROOM_PIXEL_KERNEL void fit_row(Job& job, const float* distances, float* weights, int tile,
                                   int x0, int y0, int row) {
  const int y = y0 + row;
  constexpr int D = 3 + NF;
  const int r = job.r, bands = job.bands;
  const float inv_r = 1.0f / float(r);
  Lanes centre[NF > 0 ? NF : 1];
  for (int j = 0; j < NF; ++j) centre[j] = load(job.features.at(j, x0, y));
  const Lanes centre_usable = load(job.usable.at(0, x0, y));
  for (int b = 0; b < bands; ++b) {
    Lanes a[D][D] = {};
    Lanes rhs[D][3] = {};
    const float scale = job.scales[b];
    int offset = 0;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++offset) {
        const Lanes weight = weight_of(load(distances + std::size_t(offset) * kLanes), scale) *
                             load(job.usable.at(0, x0 + dx, y + dy));
        store(weights + std::size_t(offset) * kLanes, weight);  // for the predictions below
        Lanes x[D], wx[D];
        x[0] = splat(1.0f);
        x[1] = splat(float(dx) * inv_r);
        x[2] = splat(float(dy) * inv_r);
        for (int j = 0; j < NF; ++j) x[3 + j] = load(job.features.at(j, x0 + dx, y + dy)) - centre[j];
        for (int i = 0; i < D; ++i) wx[i] = weight * x[i];
        for (int i = 0; i < D; ++i)
          for (int j = 0; j <= i; ++j) a[i][j] += wx[i] * x[j];
        for (int c = 0; c < 3; ++c) {
          const Lanes colour = load(job.colour.at(c, x0 + dx, y + dy));
          for (int i = 0; i < D; ++i) rhs[i][c] += wx[i] * colour;
        }
      }
    }
    // a[0][0] is the weight sum; 0 where the centre is unusable (or outside the image): those
    // lanes solve the identity, and their predictions carry no weight.
    const Lanes weight_sum = a[0][0];
    const LaneInts empty = weight_sum == 0.0f;
    a[0][0] = empty ? splat(1.0f) : a[0][0];
    const Lanes ridge = empty ? splat(1.0f) : weight_sum * job.params.ridge;
    for (int i = 1; i < D; ++i) a[i][i] += ridge;
    solve_lanes<D>(a, rhs);

    // The fit's prediction of every pixel q = p + (dx, dy) of its window, with its weight, into
    // the tile's buffer (origin at the tile's corner minus r; this row is `row` of the tile).
    offset = 0;
    for (int dy = -r; dy <= r; ++dy) {
      const std::size_t line = std::size_t(row + r + dy) * job.reach + r;
      for (int dx = -r; dx <= r; ++dx, ++offset) {
        const Lanes weight = load(weights + std::size_t(offset) * kLanes) * centre_usable;
        Lanes x[D];
        x[0] = splat(1.0f);
        x[1] = splat(float(dx) * inv_r);
        x[2] = splat(float(dy) * inv_r);
        for (int j = 0; j < NF; ++j) x[3 + j] = load(job.features.at(j, x0 + dx, y + dy)) - centre[j];
        for (int c = 0; c < 3; ++c) {
          Lanes prediction = rhs[0][c];
          for (int i = 1; i < D; ++i) prediction += rhs[i][c] * x[i];
          float* out = job.sums(tile, b, c) + line + dx;
          store(out, load(out) + weight * prediction);
        }
        float* out = job.sums(tile, b, 3) + line + dx;
        store(out, load(out) + weight);
      }
    }
  }
}

template <int NF>
void fit_tile(Job& job, int tile, Scratch& scratch) {
  const int x0 = (tile % job.tiles_x) * kLanes, y0 = (tile / job.tiles_x) * kLanes;
  const int r = job.r, side = 2 * r + 1;
  scratch.distances.resize(std::size_t(side) * side * kLanes * kLanes);
  int offset = 0;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx, ++offset)
      patch_distances(job.in.guide, job.in.variance, 0, 3, x0, y0, kLanes, kLanes, dx, dy,
                      job.params.patch_radius,
                      scratch.distances.data() + std::size_t(offset) * kLanes * kLanes,
                      scratch.patch);
  const int rows = std::min(kLanes, job.h - y0);
  for (int y = 0; y < rows; ++y) {
    // The row's distances, offset by offset: row y of every plane.
    scratch.row.resize(std::size_t(side) * side * kLanes);
    for (int o = 0; o < side * side; ++o)
      std::memcpy(scratch.row.data() + std::size_t(o) * kLanes,
                  scratch.distances.data() + (std::size_t(o) * kLanes + y) * kLanes,
                  sizeof(float) * kLanes);
    scratch.weights.resize(std::size_t(side) * side * kLanes);
    fit_row<NF>(job, scratch.row.data(), scratch.weights.data(), tile, x0, y0, y);
  }
}

// The output pixels of one tile: the sums of every tile whose buffer reaches them, in tile
// order, over their weights.
void reduce_tile(Job& job, int tile, std::vector<Buffer>& out) {
  const int tx = tile % job.tiles_x, ty = tile / job.tiles_x, r = job.r;
  const int x0 = tx * kLanes, y0 = ty * kLanes;
  const int rows = std::min(kLanes, job.h - y0), cols = std::min(kLanes, job.w - x0);
  const int span = (r + kLanes - 1) / kLanes;  // tiles away that still reach this one
  std::vector<float> sums(std::size_t(4) * kLanes * kLanes);
  const Buffer* usable = job.in.usable;
  for (int b = 0; b < job.bands; ++b) {
    std::fill(sums.begin(), sums.end(), 0.0f);
    for (int sy = std::max(ty - span, 0); sy <= std::min(ty + span, job.tiles_y - 1); ++sy)
      for (int sx = std::max(tx - span, 0); sx <= std::min(tx + span, job.tiles_x - 1); ++sx) {
        const int source = sy * job.tiles_x + sx;
        // This tile's pixel (x, y) in the source's buffer.
        const int bx = x0 - (sx * kLanes - r), by = y0 - (sy * kLanes - r);
        for (int y = 0; y < rows; ++y) {
          if (by + y < 0 || by + y >= job.reach) continue;
          for (int c = 0; c < 4; ++c) {
            const float* in = job.sums(source, b, c) + std::size_t(by + y) * job.reach + bx;
            float* acc = sums.data() + (std::size_t(c) * kLanes + y) * kLanes;
            for (int x = 0; x < cols; ++x)
              if (bx + x >= 0 && bx + x < job.reach) acc[x] += in[x];
          }
        }
      }
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x) {
        const std::size_t q = std::size_t(y0 + y) * job.w + (x0 + x);
        const bool keep = usable && usable->channel(0)[q] == 0.0f;
        const float weight = sums[(std::size_t(3) * kLanes + y) * kLanes + x];
        for (int c = 0; c < 3; ++c)
          out[b].channel(c)[q] = keep ? job.in.colour.channel(c)[q]
                                      : sums[(std::size_t(c) * kLanes + y) * kLanes + x] / weight;
      }
  }
}

// Row of tiles by row of tiles, so that only the buffers still to be reduced are held (2 * span
// + 1 rows of them: tens of MB, not the whole image's worth).
template <int NF>
std::vector<Buffer> run(Job& job) {
  const int span = (job.r + kLanes - 1) / kLanes;
  const int tx = job.tiles_x;
  std::vector<Buffer> out(job.bands, Buffer(job.w, job.h, 3));
  auto reduce_row = [&](int ty) {
    parallel_for_rows(tx, [&](int begin, int end) {
      for (int t = begin; t < end; ++t) reduce_tile(job, ty * tx + t, out);
    }, 1);
    // Row ty - span is reached by no later row.
    if (ty - span >= 0)
      for (int t = 0; t < tx; ++t) std::vector<float>().swap(job.tile_sums[(ty - span) * tx + t]);
  };
  for (int ty = 0; ty < job.tiles_y; ++ty) {
    parallel_for_rows(tx, [&](int begin, int end) {
      Scratch scratch;
      for (int t = begin; t < end; ++t) {
        const int tile = ty * tx + t;
        job.tile_sums[tile].assign(std::size_t(job.bands) * 4 * job.reach * job.reach, 0.0f);
        fit_tile<NF>(job, tile, scratch);
      }
    }, 1);
    if (ty - span >= 0) reduce_row(ty - span);
  }
  for (int ty = std::max(job.tiles_y - span, 0); ty < job.tiles_y; ++ty) reduce_row(ty);
  return out;
}

}  // namespace

std::vector<Buffer> collaborative_regression(const RegressionInput& in,
                                             const RegressionParams& params) {
  const int w = in.colour.width, h = in.colour.height, r = params.window_radius;
  const int nf = in.features.channels, bands = int(params.bandwidths.size());
  assert(nf >= 0 && nf <= kMaxFeatures && bands >= 1 && bands <= kMaxBandwidths && r >= 1);
  Job job{in,
          params,
          w,
          h,
          r,
          bands,
          (w + kLanes - 1) / kLanes,
          (h + kLanes - 1) / kLanes,
          Padded(w, h, 3, r),
          Padded(w, h, std::max(nf, 1), r),
          Padded(w, h, 1, r),
          {},
          kLanes + 2 * r,
          {}};
  job.tile_sums.resize(std::size_t(job.tiles_x) * job.tiles_y);
  job.colour.copy_from(in.colour);
  if (nf > 0) job.features.copy_from(in.features);
  if (in.usable)
    job.usable.copy_from(*in.usable);
  else
    for (int y = 0; y < h; ++y) std::fill_n(job.usable.at(0, 0, y), w, 1.0f);
  // The data weight multiplies the usable plane: every fit's weights and every gather's
  // (reduce_tile still keeps the input where `usable` itself is 0).
  if (in.data_weight)
    for (int y = 0; y < h; ++y) {
      float* u = job.usable.at(0, 0, y);
      const float* d = in.data_weight->channel(0) + std::size_t(y) * w;
      for (int x = 0; x < w; ++x) u[x] *= d[x];
    }
  for (int b = 0; b < bands; ++b)
    job.scales.push_back(kLog2e / (params.bandwidths[b] * params.bandwidths[b]));
  switch (nf) {
    case 0: return run<0>(job);
    case 1: return run<1>(job);
    case 2: return run<2>(job);
    case 3: return run<3>(job);
    case 4: return run<4>(job);
    case 5: return run<5>(job);
    default: return run<6>(job);
  }
}

}  // namespace darkroom::denoise
