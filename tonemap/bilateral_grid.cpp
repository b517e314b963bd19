// The bilateral grid (Paris & Durand 2006, sect. 4; Chen, Paris & Durand 2007, sect. 3): the
// bilateral filter is a 3-D Gaussian blur of the homogeneous pair (v·w, w) living on the surface
// z = v(x, y), followed by sampling at (x, y, v(x, y)) and a division. The blur is smooth, so the
// 3-D space can be sampled at cells of about σ; see bilateral.h.
//
// THE ALGORITHM: splat (trilinear) → blur (separable Gaussian in y, x, z; zero outside) → slice
// (trilinear) → divide. THE SCHEDULE: splat over bands of pixel rows one grid row high, each band
// writing two private grid slabs (its lower and upper grid rows), added afterwards in a fixed
// order (no atomics, deterministic); blur over grid rows/columns; slice over pixel rows. Every
// pixel is read once by the splat and once by the slice.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/bilateral.h"

namespace darkroom {
namespace {

struct ValueRange {
  float min = std::numeric_limits<float>::infinity();
  float max = -std::numeric_limits<float>::infinity();
};

ValueRange finite_range(std::span<const float> in, int width, int height) {
  return parallel_reduce_rows(
      height, ValueRange{},
      [&](int y0, int y1) {
        ValueRange r;
        for (std::size_t i = std::size_t(y0) * width; i < std::size_t(y1) * width; ++i)
          if (std::isfinite(in[i])) r.min = std::min(r.min, in[i]), r.max = std::max(r.max, in[i]);
        return r;
      },
      [](ValueRange a, ValueRange b) {
        return ValueRange{std::min(a.min, b.min), std::max(a.max, b.max)};
      });
}

// A normalised Gaussian of σ = `sigma` cells, truncated at 3σ (at least one tap each side).
std::vector<float> gaussian_taps(double sigma) {
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<float> taps(2 * radius + 1);
  double total = 0;
  for (int t = -radius; t <= radius; ++t) total += std::exp(-double(t) * t / (2 * sigma * sigma));
  for (int t = -radius; t <= radius; ++t)
    taps[t + radius] = float(std::exp(-double(t) * t / (2 * sigma * sigma)) / total);
  return taps;
}

// The grid blur's σ in cells (see BilateralGridSettings::compensate_interpolation): the splat's
// and the slice's tents add 1/6 cell² of variance each. Never below half the uncompensated σ.
double blur_sigma(double cell_fraction, bool compensate) {
  const double sigma = 1.0 / cell_fraction;
  if (!compensate) return sigma;
  return std::sqrt(std::max(sigma * sigma - 1.0 / 3.0, 0.25 * sigma * sigma));
}

// Blurs `count` interleaved (v·w, w) pairs, element i at line[i * stride], zero outside.
void blur_line(float* line, int count, std::size_t stride, const std::vector<float>& taps,
               std::vector<float>& scratch) {
  const int radius = int(taps.size() / 2);
  scratch.resize(2 * std::size_t(count));
  for (int i = 0; i < count; ++i) {
    scratch[2 * i] = line[i * stride];
    scratch[2 * i + 1] = line[i * stride + 1];
  }
  for (int i = 0; i < count; ++i) {
    float a = 0, b = 0;
    const int t0 = std::max(-radius, -i), t1 = std::min(radius, count - 1 - i);
    for (int t = t0; t <= t1; ++t) {
      a += taps[t + radius] * scratch[2 * (i + t)];
      b += taps[t + radius] * scratch[2 * (i + t) + 1];
    }
    line[i * stride] = a;
    line[i * stride + 1] = b;
  }
}

// What the per-pixel kernels need of the grid: pixel columns' x nodes, and the z axis.
struct SplatGeometry {
  int width, nz;
  float vmin, inv_cell_r;
  const int* column_node;  // x node below, as the offset of its (z = 0) pair in a grid row
  const float* column_f;   // weight of the x node above
};

// The z node below v and the weight of the one above. Values relative to vmin: small, and a shift
// of every value (an exposure change in log units) leaves them as they were. Clamped so that a
// value rounded just outside stays in the grid; absent values (non-finite) land in node 0.
inline void z_node(const SplatGeometry& g, float v, int& i, float& f) {
  const bool here = std::isfinite(v);
  const float z = std::min(std::max(((here ? v : g.vmin) - g.vmin) * g.inv_cell_r, 0.0f),
                           float(g.nz - 1));
  i = std::min(int(z), g.nz - 2);
  f = z - float(i);
}

// Four floats as one value (GCC vector extension): a pair (v·w, w) at two neighbouring z nodes.
using Quad = float __attribute__((vector_size(16)));
using Quad4i = int __attribute__((vector_size(16)));
inline Quad load_quad(const float* p) {
  Quad q;
  std::memcpy(&q, p, sizeof q);
  return q;
}
inline void store_quad(float* p, Quad q) { std::memcpy(p, &q, sizeof q); }

// Per-thread scratch rows (common/parallel.h: no allocation per row or per task).
struct GridScratch {};
float* thread_floats(int which, std::size_t n) { return thread_scratch<GridScratch>(which, n).data(); }

// THE SCHEDULE of the pixel loops: each is a plain function over one row, compiled once per
// target of common/simd.h. Splat: the node offsets and weights in a
// vectorised loop, then the 8 scattered adds per pixel (scalar: neighbours hit the same nodes).
// An absent pixel adds zeros (weights 0) instead of branching.
DARKROOM_PIXEL_KERNEL
void splat_row(const SplatGeometry& geometry, const float* __restrict values,
               float* __restrict slab, float* __restrict scratch) {
  const SplatGeometry g = geometry;  // a local copy: the stores below cannot alias its fields
  const int width = g.width;
  int* __restrict node = reinterpret_cast<int*>(scratch);
  float* __restrict w0 = scratch + width;  // weight of z node i (0 if absent)
  float* __restrict w1 = scratch + 2 * std::size_t(width);
  float* __restrict d = scratch + 3 * std::size_t(width);  // v − vmin (0 if absent)
  for (int x = 0; x < width; ++x) {
    const float v = values[x];
    const bool here = std::isfinite(v);
    int zi;
    float zf;
    z_node(g, v, zi, zf);
    node[x] = g.column_node[x] + 2 * zi;
    w0[x] = here ? 1.0f - zf : 0.0f;
    w1[x] = here ? zf : 0.0f;
    d[x] = here ? v - g.vmin : 0.0f;
  }
  // Neighbouring pixels mostly hit the same nodes, and each add would wait for the one before
  // (through store-to-load forwarding): the row is walked as four interleaved quarters instead,
  // whose nodes differ, so four such chains run at once. Per pixel: (v·w, w) of
  // both z nodes, as one 4-float vector per x node.
  const std::size_t dx = std::size_t(g.nz) * 2;
  const auto add = [&](int x) {
    float* s = slab + node[x];
    const float fx = g.column_f[x], ex = 1.0f - fx;
    const Quad dv = {d[x], 1.0f, d[x], 1.0f};
    const Quad wz = {w0[x], w0[x], w1[x], w1[x]};
    store_quad(s, load_quad(s) + dv * (ex * wz));
    store_quad(s + dx, load_quad(s + dx) + dv * (fx * wz));
  };
  const int quarter = width / 4;
  for (int i = 0; i < quarter; ++i) add(i), add(quarter + i), add(2 * quarter + i), add(3 * quarter + i);
  for (int x = 4 * quarter; x < width; ++x) add(x);
}

DARKROOM_PIXEL_KERNEL
void add_weighted(const float* __restrict slab, std::size_t n, float w_lower, float w_upper,
                  float* __restrict lower, float* __restrict upper) {
  for (std::size_t k = 0; k < n; ++k) lower[k] += w_lower * slab[k], upper[k] += w_upper * slab[k];
}

DARKROOM_PIXEL_KERNEL
void lerp_rows(const float* __restrict g0, const float* __restrict g1, float f, std::size_t n,
               float* __restrict out) {
  for (std::size_t k = 0; k < n; ++k) out[k] = g0[k] + f * (g1[k] - g0[k]);
}

// Slice of one row from its y-interpolated slab: x and z lerps of (v·w, w), then the division.
// Three loops: node offsets (vectorised), the lerps (4-float vectors, one pixel at a time: the
// node loads are gathers), the division and the selects (vectorised).
DARKROOM_PIXEL_KERNEL
void slice_pixels(const SplatGeometry& geometry, const float* __restrict values,
                  const float* __restrict slab, float* __restrict filtered,
                  float* __restrict scratch) {
  const SplatGeometry g = geometry;  // a local copy: the stores below cannot alias its fields
  const int width = g.width;
  int* __restrict node = reinterpret_cast<int*>(scratch);
  float* __restrict zf = scratch + width;
  float* __restrict nd = scratch + 2 * std::size_t(width);  // (v·w, w) per pixel, then the ratio
  for (int x = 0; x < width; ++x) {
    int zi;
    z_node(g, values[x], zi, zf[x]);
    node[x] = g.column_node[x] + 2 * zi;
  }
  const std::size_t dx = std::size_t(g.nz) * 2;
  for (int x = 0; x < width; ++x) {
    const float* s = slab + node[x];
    const Quad lower = load_quad(s);  // (v·w, w) at z nodes i, i + 1; x node below
    const Quad t = lower + g.column_f[x] * (load_quad(s + dx) - lower);
    const Quad upper_z = __builtin_shuffle(t, Quad4i{2, 3, 2, 3});
    const Quad r = t + zf[x] * (upper_z - t);
    nd[2 * std::size_t(x)] = r[0], nd[2 * std::size_t(x) + 1] = r[1];
  }
  // The quotient in a loop of its own: GCC's AVX2 clone leaves a select of a quotient scalar.
  for (int x = 0; x < width; ++x) {
    const float num = nd[2 * std::size_t(x)], den = nd[2 * std::size_t(x) + 1];
    zf[x] = num / (den > 0 ? den : 1.0f);
  }
  for (int x = 0; x < width; ++x) {
    const float v = values[x];
    // The pixel's own splat keeps the weight > 0; the guard is for float underflow only.
    const bool weighted = nd[2 * std::size_t(x) + 1] > 0;
    const float base = weighted ? g.vmin + zf[x] : v;
    filtered[x] = std::isfinite(v) ? base : -std::numeric_limits<float>::infinity();
  }
}

}  // namespace

BilateralGrid::BilateralGrid(int width, int height, double sigma_spatial, double sigma_range,
                             float vmin, float vmax, const BilateralGridSettings& settings)
    : width_(width), height_(height), vmin_(vmin), settings_(settings) {
  if (!(sigma_spatial > 0) || !(sigma_range > 0) || !std::isfinite(sigma_spatial) ||
      !std::isfinite(sigma_range))
    fail("bilateral grid: sigmas must be finite and > 0 (got {}, {})", sigma_spatial, sigma_range);
  if (!(settings.spatial_cell > 0 && settings.spatial_cell <= 4) ||
      !(settings.range_cell > 0 && settings.range_cell <= 4))
    fail("bilateral grid: cells must be in (0, 4] sigmas (got {}, {})", settings.spatial_cell,
         settings.range_cell);
  if (!(vmin <= vmax) || !std::isfinite(vmin) || !std::isfinite(vmax))
    fail("bilateral grid: bad value range [{}, {}]", vmin, vmax);
  // Node (i, j, k) sits at pixel (i·cell_s, j·cell_s) — one cell for x and y, so the filter is
  // isotropic whatever the aspect ratio — and at value vmin + k·cell_r.
  const double cell_s = settings.spatial_cell * sigma_spatial,
               cell_r = settings.range_cell * sigma_range;
  const double nx = std::floor((width - 1) / cell_s) + 2,
               ny = std::floor((height - 1) / cell_s) + 2;
  const double nz = std::floor((double(vmax) - vmin) / cell_r) + 2;
  if (nx * ny * nz > std::max(4.0 * double(width) * height, double(1 << 22)))
    fail(
        "bilateral grid: {:.0f}x{:.0f}x{:.0f} cells for a {}x{} image (sigma_s {} px, sigma_r {} "
        "over a range of {}); "
        "use larger cells or the exact path",
        nx, ny, nz, width, height, sigma_spatial, sigma_range, double(vmax) - vmin);
  nx_ = int(nx), ny_ = int(ny), nz_ = int(nz);
  inv_cell_r_ = float(1.0 / cell_r);
  row_floats_ = std::size_t(nx_) * nz_ * 2;
  const auto cell_of = [](double g, int n) {
    const int i = std::min(int(g), n - 2);
    return Cell{i, float(g - i)};
  };
  column_node_.resize(width);
  column_f_.resize(width);
  row_.resize(height);
  for (int x = 0; x < width; ++x) {
    const Cell c = cell_of(x / cell_s, nx_);
    column_node_[x] = c.i * nz_ * 2, column_f_[x] = c.f;
  }
  for (int y = 0; y < height; ++y) row_[y] = cell_of(y / cell_s, ny_);
  band_begin_.assign(ny_, height);
  for (int y = height - 1; y >= 0; --y) band_begin_[row_[y].i] = y;
  for (int j = ny_ - 2; j >= 0; --j) band_begin_[j] = std::min(band_begin_[j], band_begin_[j + 1]);
  grid_.assign(row_floats_ * ny_, 0.0f);
}

void BilateralGrid::splat(const std::function<void(int, float*)>& row_values) {
  // Chen et al. 2007, sect. 3.1, with trilinear instead of nearest weights. Band j adds into node
  // row j directly (no other band writes there) and into its own copy of node row j + 1, added
  // afterwards in a fixed order: no atomics, deterministic for any thread count.
  std::vector<float> upper(row_floats_ * (ny_ - 1), 0.0f);
  // Each pixel row is splatted in x and z into a row slab first (4 nodes, 8 adds per pixel),
  // which is then added to the two node rows with the row's y weights (vectorised).
  const SplatGeometry geo{width_, nz_, vmin_, inv_cell_r_, column_node_.data(), column_f_.data()};
  parallel_for_rows(
      ny_ - 1,
      [&](int j0, int j1) {
        float* values = thread_floats(0, std::size_t(width_));
        float* slab = thread_floats(1, row_floats_);
        float* scratch = thread_floats(2, 4 * std::size_t(width_));
        for (int j = j0; j < j1; ++j) {
          float* lower_row = grid_.data() + row_floats_ * j;
          float* upper_row = upper.data() + row_floats_ * j;
          for (int y = band_begin_[j]; y < band_begin_[j + 1]; ++y) {
            row_values(y, values);
            std::fill_n(slab, row_floats_, 0.0f);
            splat_row(geo, values, slab, scratch);
            const float wy1 = row_[y].f;
            add_weighted(slab, row_floats_, 1.0f - wy1, wy1, lower_row, upper_row);
          }
        }
      },
      1);
  parallel_for_rows(
      ny_ - 1,
      [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
          for (std::size_t k = 0; k < row_floats_; ++k)
            grid_[row_floats_ * (j + 1) + k] += upper[row_floats_ * j + k];
      },
      1);
}

void BilateralGrid::blur() {
  // Paris & Durand 2006, sect. 4.1: a Gaussian of σs/cell_s, σr/cell_r cells along each axis.
  const std::vector<float> taps_s =
      gaussian_taps(blur_sigma(settings_.spatial_cell, settings_.compensate_interpolation));
  const std::vector<float> taps_r =
      gaussian_taps(blur_sigma(settings_.range_cell, settings_.compensate_interpolation));
  const int nx = nx_, nz = nz_;
  parallel_for_rows(
      ny_,
      [&](int j0, int j1) {
        std::vector<float> scratch;
        for (int j = j0; j < j1; ++j) {
          float* g = grid_.data() + row_floats_ * j;
          for (int i = 0; i < nx; ++i)
            blur_line(g + std::size_t(i) * nz * 2, nz, 2, taps_r, scratch);
          for (int k = 0; k < nz; ++k)
            blur_line(g + 2 * k, nx, std::size_t(nz) * 2, taps_s, scratch);
        }
      },
      1);
  parallel_for_rows(
      nx_,
      [&](int i0, int i1) {
        std::vector<float> scratch;
        for (int i = i0; i < i1; ++i)
          for (int k = 0; k < nz; ++k)
            blur_line(grid_.data() + (std::size_t(i) * nz + k) * 2, ny_, row_floats_, taps_s,
                      scratch);
      },
      1);
}

void BilateralGrid::slice_row(int y, const float* values, float* filtered) const {
  // Chen et al. 2007, sect. 3.3: trilinear interpolation of both components, then the division.
  // The y interpolation is shared by the whole row, so it is done once, into a (x, z) slab:
  // nx·nz lerps per row instead of 4 per pixel (halves the slice on large images).
  const Cell cy = row_[y];
  float* slab = thread_floats(3, row_floats_);
  const float* g0 = grid_.data() + row_floats_ * cy.i;
  lerp_rows(g0, g0 + row_floats_, cy.f, row_floats_, slab);
  const SplatGeometry geo{width_, nz_, vmin_, inv_cell_r_, column_node_.data(), column_f_.data()};
  slice_pixels(geo, values, slab, filtered, thread_floats(2, 4 * std::size_t(width_)));
}

void bilateral_grid(std::span<const float> in, std::span<float> out, int width, int height,
                    double sigma_spatial, double sigma_range,
                    const BilateralGridSettings& settings) {
  assert(in.size() == std::size_t(width) * height && out.size() == in.size());
  const ValueRange range = finite_range(in, width, height);
  if (!(range.min <= range.max)) {  // nothing finite: everything is absent
    std::fill(out.begin(), out.end(), -std::numeric_limits<float>::infinity());
    return;
  }
  BilateralGrid grid(width, height, sigma_spatial, sigma_range, range.min, range.max, settings);
  grid.splat([&](int y, float* values) {
    std::copy_n(in.data() + std::size_t(y) * width, width, values);
  });
  grid.blur();
  // Row by row through a copy, so that `out` may alias `in`.
  parallel_for_rows(
      height,
      [&](int y0, int y1) {
        std::vector<float> values(width);
        for (int y = y0; y < y1; ++y) {
          std::copy_n(in.data() + std::size_t(y) * width, width, values.data());
          grid.slice_row(y, values.data(), out.data() + std::size_t(y) * width);
        }
      },
      4);
}

}  // namespace darkroom
