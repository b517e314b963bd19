// The fast collaborative regression (regression.h), in two passes over tiles of 16 x 16 pixels.
//
// Fit: per tile, the patch distances of its centres at every offset of the window (one plane of
// 16 x 16 per offset, shared by all bandwidths); then per tile row — 16 centres, one per SIMD
// lane — the normal equations of every bandwidth summed over the window's offsets, and solved
// by a Cholesky factorisation run in the 16 lanes at once. The coefficients go to planes.
// Gather: per tile of outputs q and per offset, the distances of the centres p = q - offset (the
// same definition, recomputed: keeping every plane of the image would take hundreds of MB), and
// each centre's prediction of q added with its weight.
// Each output pixel is written by one tile alone, from sums taken in a fixed order: the result
// does not depend on the thread count. Inputs are copied once into planes padded by the window
// (zeros; 0 = unusable outside the image), so that every 16-lane load at an offset stays inside.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "common/parallel.h"
#include "common/simd.h"
#include "renderer/denoise/patch_distance.h"
#include "renderer/denoise/regression.h"
#include "tonemap/fast_math.h"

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
  std::vector<Padded> beta;  // per bandwidth: (3 + features) x 3 coefficient planes
  std::vector<float> scales;  // per bandwidth: log2(e) / k^2
};

struct Scratch {
  PatchScratch patch;
  std::vector<float> distances;  // fit: one 16 x 16 plane per offset; gather: one plane
  std::vector<float> row;        // fit: one tile row of every plane, offset after offset
};

// Cholesky solve of 16 symmetric systems (one per lane): a (lower triangle, row-major d x d)
// times beta = rhs (d x 3). Overwrites a with its factor.
template <int D>
inline void solve_lanes(float (&a)[D][D][kLanes], float (&rhs)[D][3][kLanes]) {
  for (int j = 0; j < D; ++j) {
    float inv[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      float diag = a[j][j][l];
      for (int k = 0; k < j; ++k) diag -= a[j][k][l] * a[j][k][l];
      const float root = std::sqrt(std::max(diag, 1e-30f));
      a[j][j][l] = root;
      inv[l] = 1.0f / root;
    }
    for (int i = j + 1; i < D; ++i)
      for (int l = 0; l < kLanes; ++l) {
        float v = a[i][j][l];
        for (int k = 0; k < j; ++k) v -= a[i][k][l] * a[j][k][l];
        a[i][j][l] = v * inv[l];
      }
  }
  for (int c = 0; c < 3; ++c) {
    for (int i = 0; i < D; ++i)  // L z = rhs
      for (int l = 0; l < kLanes; ++l) {
        float v = rhs[i][c][l];
        for (int k = 0; k < i; ++k) v -= a[i][k][l] * rhs[k][c][l];
        rhs[i][c][l] = v / a[i][i][l];
      }
    for (int i = D - 1; i >= 0; --i)  // L^T beta = z
      for (int l = 0; l < kLanes; ++l) {
        float v = rhs[i][c][l];
        for (int k = i + 1; k < D; ++k) v -= a[k][i][l] * rhs[k][c][l];
        rhs[i][c][l] = v / a[i][i][l];
      }
  }
}

template <int NF>
DARKROOM_PIXEL_KERNEL void fit_row(Job& job, const float* distances, int x0, int y) {
  constexpr int D = 3 + NF;
  const int r = job.r, bands = job.bands;
  const float inv_r = 1.0f / float(r);
  float centre[NF > 0 ? NF : 1][kLanes];
  for (int j = 0; j < NF; ++j) std::memcpy(centre[j], job.features.at(j, x0, y), sizeof(centre[j]));
  for (int b = 0; b < bands; ++b) {
    float a[D][D][kLanes] = {};
    float rhs[D][3][kLanes] = {};
    const float scale = job.scales[b];
    int offset = 0;
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx, ++offset) {
        const float* dist = distances + std::size_t(offset) * kLanes;
        const float* u = job.usable.at(0, x0 + dx, y + dy);
        float x[D][kLanes], wx[D][kLanes], colour[3][kLanes];
        for (int l = 0; l < kLanes; ++l) {
          const float weight = fast::exp2(-std::max(dist[l], 0.0f) * scale) * u[l];
          x[0][l] = 1.0f;
          x[1][l] = float(dx) * inv_r;
          x[2][l] = float(dy) * inv_r;
          wx[0][l] = weight;
        }
        for (int j = 0; j < NF; ++j) {
          const float* f = job.features.at(j, x0 + dx, y + dy);
          for (int l = 0; l < kLanes; ++l) x[3 + j][l] = f[l] - centre[j][l];
        }
        for (int i = 1; i < D; ++i)
          for (int l = 0; l < kLanes; ++l) wx[i][l] = wx[0][l] * x[i][l];
        for (int c = 0; c < 3; ++c)
          std::memcpy(colour[c], job.colour.at(c, x0 + dx, y + dy), sizeof(colour[c]));
        for (int i = 0; i < D; ++i) {
          for (int j = 0; j <= i; ++j)
            for (int l = 0; l < kLanes; ++l) a[i][j][l] += wx[i][l] * x[j][l];
          for (int c = 0; c < 3; ++c)
            for (int l = 0; l < kLanes; ++l) rhs[i][c][l] += wx[i][l] * colour[c][l];
        }
      }
    }
    // a[0][0] is the weight sum; 0 where the centre is unusable (or outside the image): those
    // lanes solve the identity and their coefficients, never used, are 0.
    for (int l = 0; l < kLanes; ++l) {
      const float weight_sum = a[0][0][l];
      const float ridge = job.params.ridge * weight_sum;
      if (weight_sum == 0.0f) a[0][0][l] = 1.0f;
      for (int i = 1; i < D; ++i) a[i][i][l] += weight_sum == 0.0f ? 1.0f : ridge;
    }
    solve_lanes<D>(a, rhs);
    const float* centre_usable = job.usable.at(0, x0, y);
    for (int i = 0; i < D; ++i)
      for (int c = 0; c < 3; ++c) {
        float* out = job.beta[b].at(i * 3 + c, x0, y);
        for (int l = 0; l < kLanes; ++l) out[l] = centre_usable[l] != 0.0f ? rhs[i][c][l] : 0.0f;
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
    fit_row<NF>(job, scratch.row.data(), x0, y0 + y);
  }
}

template <int NF>
DARKROOM_PIXEL_KERNEL void gather_rows(Job& job, const float* distances, int x0, int y0,
                                       int rows, int dx, int dy, float (*sums)[4][kLanes]) {
  constexpr int D = 3 + NF;
  const float inv_r = 1.0f / float(job.r);
  for (int y = 0; y < rows; ++y) {
    const int qy = y0 + y, py = qy - dy;
    const float* dist = distances + std::size_t(y) * kLanes;
    const float* u = job.usable.at(0, x0 - dx, py);
    float x[D][kLanes];
    for (int l = 0; l < kLanes; ++l) {
      x[0][l] = 1.0f;
      x[1][l] = float(dx) * inv_r;
      x[2][l] = float(dy) * inv_r;
    }
    for (int j = 0; j < NF; ++j) {
      const float* fq = job.features.at(j, x0, qy);
      const float* fp = job.features.at(j, x0 - dx, py);
      for (int l = 0; l < kLanes; ++l) x[3 + j][l] = fq[l] - fp[l];
    }
    for (int b = 0; b < job.bands; ++b) {
      float weight[kLanes];
      for (int l = 0; l < kLanes; ++l)
        weight[l] = fast::exp2(-std::max(dist[l], 0.0f) * job.scales[b]) * u[l];
      float (*acc)[kLanes] = sums[std::size_t(b) * kLanes + y];
      for (int c = 0; c < 3; ++c) {
        float prediction[kLanes] = {};
        for (int i = 0; i < D; ++i) {
          const float* beta = job.beta[b].at(i * 3 + c, x0 - dx, py);
          for (int l = 0; l < kLanes; ++l) prediction[l] += beta[l] * x[i][l];
        }
        for (int l = 0; l < kLanes; ++l) acc[c][l] += weight[l] * prediction[l];
      }
      for (int l = 0; l < kLanes; ++l) acc[3][l] += weight[l];
    }
  }
}

template <int NF>
void gather_tile(Job& job, int tile, Scratch& scratch, std::vector<Buffer>& out) {
  const int x0 = (tile % job.tiles_x) * kLanes, y0 = (tile / job.tiles_x) * kLanes;
  const int r = job.r, rows = std::min(kLanes, job.h - y0), cols = std::min(kLanes, job.w - x0);
  scratch.distances.resize(std::size_t(kLanes) * kLanes);
  // sums[b * 16 + row][0..2] = weighted predictions, [3] = weights.
  std::vector<float> storage(std::size_t(job.bands) * kLanes * 4 * kLanes, 0.0f);
  auto sums = reinterpret_cast<float (*)[4][kLanes]>(storage.data());
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      // Centres p = q - (dx, dy), their neighbour q at +(dx, dy).
      patch_distances(job.in.guide, job.in.variance, 0, 3, x0 - dx, y0 - dy, kLanes, kLanes, dx,
                      dy, job.params.patch_radius, scratch.distances.data(), scratch.patch);
      gather_rows<NF>(job, scratch.distances.data(), x0, y0, rows, dx, dy, sums);
    }
  const Buffer* usable = job.in.usable;
  for (int b = 0; b < job.bands; ++b)
    for (int y = 0; y < rows; ++y)
      for (int l = 0; l < cols; ++l) {
        const std::size_t q = std::size_t(y0 + y) * job.w + (x0 + l);
        const bool keep = usable && usable->channel(0)[q] == 0.0f;
        const float* acc = sums[std::size_t(b) * kLanes + y][0];
        for (int c = 0; c < 3; ++c)
          out[b].channel(c)[q] =
              keep ? job.in.colour.channel(c)[q] : acc[c * kLanes + l] / acc[3 * kLanes + l];
      }
}

template <int NF>
std::vector<Buffer> run(Job& job) {
  const int tiles = job.tiles_x * job.tiles_y;
  parallel_for_rows(tiles, [&](int begin, int end) {
    Scratch scratch;
    for (int t = begin; t < end; ++t) fit_tile<NF>(job, t, scratch);
  }, 1);
  std::vector<Buffer> out(job.bands, Buffer(job.w, job.h, 3));
  parallel_for_rows(tiles, [&](int begin, int end) {
    Scratch scratch;
    for (int t = begin; t < end; ++t) gather_tile<NF>(job, t, scratch, out);
  }, 1);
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
          {}};
  job.colour.copy_from(in.colour);
  if (nf > 0) job.features.copy_from(in.features);
  if (in.usable)
    job.usable.copy_from(*in.usable);
  else
    for (int y = 0; y < h; ++y) std::fill_n(job.usable.at(0, 0, y), w, 1.0f);
  for (int b = 0; b < bands; ++b) {
    job.beta.emplace_back(w, h, (3 + nf) * 3, r);
    job.scales.push_back(kLog2e / (params.bandwidths[b] * params.bandwidths[b]));
  }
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
