// The fast paths' direct float FIR of gaussian_blur (see gaussian_blur.h for its accuracy and
// cost), also the decimated method's blur of its small planes.
#include "tonemap/gaussian_fir.h"

#include <algorithm>
#include <array>
#include <tuple>
#include <utility>

#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/gaussian_blur.h"

namespace darkroom::gaussian_detail {

namespace {

// Rows per task of fir_rows: the 2r + 2 input rows of the vertical pass stay in L2 from one pair
// of rows to the next, so a task reads its input about once.
constexpr int kFirStrip = 64;

// The FIR's two passes for a radius known at compile time (every radius the default settings
// use: ceil(4σ) <= 10 below σ 2.5, and the decimated method's small planes' ceil(4.5 s) <= 12 for
// s < 2.5): the taps unrolled, each output accumulated in a register in
// one pass — the same sums in the same order as the generic loops below, which make one pass
// over the output row per tap. Measured on 16.8 Mpx, σ 1.02 (radius 5): 22 ms → 8 ms a blur.
template <int kRadius>
DARKROOM_PIXEL_KERNEL void fir_row_fixed(const float* __restrict padded, float* __restrict dst,
                                         std::size_t w, const float* taps,
                                         const float* __restrict norm) {
  float g[kRadius + 1];
  for (int k = 0; k <= kRadius; ++k) g[k] = taps[k];
  for (std::size_t x = 0; x < w; ++x) {
    float acc = g[0] * padded[x];
    for (int k = 1; k <= kRadius; ++k) acc += g[k] * (padded[x - k] + padded[x + k]);
    dst[x] = acc * norm[x];
  }
}

template <int kRadius>
DARKROOM_PIXEL_KERNEL void fir_column_row_fixed(const float* const* rows, float* __restrict dst,
                                                std::size_t w, const float* taps, float norm) {
  float g[kRadius + 1];
  const float* row[2 * kRadius + 1];
  for (int k = 0; k <= kRadius; ++k) g[k] = taps[k];
  for (int k = 0; k <= 2 * kRadius; ++k) row[k] = rows[k];
  for (std::size_t x = 0; x < w; ++x) {
    float acc = g[0] * row[kRadius][x];
    for (int k = 1; k <= kRadius; ++k) acc += g[k] * (row[kRadius - k][x] + row[kRadius + k][x]);
    dst[x] = acc * norm;
  }
}

// Two output rows y, y + 1 of fir_column_row_fixed at once: rows[0 … 2r + 1] are the input rows
// y − r … y + 1 + r, each loaded once for both (the same sums, in the same order).
template <int kRadius>
DARKROOM_PIXEL_KERNEL void fir_column_rows2_fixed(const float* const* rows, float* __restrict dst0,
                                                  float* __restrict dst1, std::size_t w,
                                                  const float* taps, float norm0, float norm1) {
  float g[kRadius + 1];
  const float* row[2 * kRadius + 2];
  for (int k = 0; k <= kRadius; ++k) g[k] = taps[k];
  for (int k = 0; k <= 2 * kRadius + 1; ++k) row[k] = rows[k];
  for (std::size_t x = 0; x < w; ++x) {
    float acc0 = g[0] * row[kRadius][x], acc1 = g[0] * row[kRadius + 1][x];
    for (int k = 1; k <= kRadius; ++k) {
      acc0 += g[k] * (row[kRadius - k][x] + row[kRadius + k][x]);
      acc1 += g[k] * (row[kRadius + 1 - k][x] + row[kRadius + 1 + k][x]);
    }
    dst0[x] = acc0 * norm0;
    dst1[x] = acc1 * norm1;
  }
}

DARKROOM_PIXEL_KERNEL
void fir_row_any(const float* __restrict padded, float* __restrict dst, std::size_t w,
                 const float* taps, int radius, const float* __restrict norm) {
  for (std::size_t x = 0; x < w; ++x) dst[x] = taps[0] * padded[x];
  for (int k = 1; k <= radius; ++k) {
    const float g = taps[k];
    const float* left = padded - k;
    const float* right = padded + k;
    for (std::size_t x = 0; x < w; ++x) dst[x] += g * (left[x] + right[x]);
  }
  for (std::size_t x = 0; x < w; ++x) dst[x] *= norm[x];
}

DARKROOM_PIXEL_KERNEL
void fir_column_row_any(const float* const* rows, float* __restrict dst, std::size_t w,
                        const float* taps, int radius, float norm) {
  const float* centre = rows[radius];
  for (std::size_t x = 0; x < w; ++x) dst[x] = taps[0] * centre[x];
  for (int k = 1; k <= radius; ++k) {
    const float g = taps[k];
    const float* up = rows[radius - k];
    const float* down = rows[radius + k];
    for (std::size_t x = 0; x < w; ++x) dst[x] += g * (up[x] + down[x]);
  }
  for (std::size_t x = 0; x < w; ++x) dst[x] *= norm;
}

// Radius r → its fixed-radius kernels (index r − 1), 1 … kFixedFirRadii.
constexpr int kFixedFirRadii = 12;
template <int... R>
constexpr auto fir_tables(std::integer_sequence<int, R...>) {
  return std::tuple{std::array{&fir_row_fixed<R + 1>...},
                    std::array{&fir_column_row_fixed<R + 1>...},
                    std::array{&fir_column_rows2_fixed<R + 1>...}};
}
constexpr auto kFixedFir = fir_tables(std::make_integer_sequence<int, kFixedFirRadii>{});

void fir_row(const float* padded, float* dst, std::size_t w, const float* taps, int radius,
             const float* norm) {
  if (radius <= kFixedFirRadii)
    return std::get<0>(kFixedFir)[radius - 1](padded, dst, w, taps, norm);
  fir_row_any(padded, dst, w, taps, radius, norm);
}

void fir_column_row(const float* const* rows, float* dst, std::size_t w, const float* taps,
                    int radius, float norm) {
  if (radius <= kFixedFirRadii) return std::get<1>(kFixedFir)[radius - 1](rows, dst, w, taps, norm);
  fir_column_row_any(rows, dst, w, taps, radius, norm);
}

}  // namespace

void fir_rows(std::span<const float> in, int width, int height, std::span<const FirKernel> kernels,
              const std::function<void(int, const float* const*)>& row_fn) {
  const std::size_t count = kernels.size(), w = std::size_t(width);
  std::vector<int> radius(count);
  int r_max = 0;
  for (std::size_t j = 0; j < count; ++j) {
    radius[j] = int(kernels[j].taps.size()) - 1;
    r_max = std::max(r_max, radius[j]);
  }
  // The vertical pass first, straight from `in`, two output rows at a time, into a row with r
  // zeros either side; then the horizontal pass of that row. Nothing is computed twice and
  // nothing is kept from row to row but the input rows in L2. (Five kernels of radius 1 … 7 on
  // 16.8 Mpx: 26–28 ms horizontal first, its rows kept in a ring per kernel (1.15 MB a thread, more
  // than L2) with 2r halo rows filtered again per strip; 20 ms vertical first; 19 ms two rows at a
  // time.)
  const std::size_t r = std::size_t(r_max), padded_w = w + 2 * r;
  parallel_for_rows(
      height,
      [&](int y0, int y1) {
        float* zeros = thread_buffer(0, w).data();  // the rows outside the plane
        std::fill_n(zeros, w, 0.0f);
        float* columns =
            thread_buffer(1, 2 * padded_w).data();  // rows y, y + 1 of the vertical pass
        std::fill_n(columns, 2 * padded_w, 0.0f);
        float* outs = thread_buffer(2, 2 * count * w).data();  // rows y, y + 1 of each blur
        float* column[2] = {columns + r, columns + padded_w + r};
        std::vector<const float*> window(2 * r + 2),
            rows[2] = {std::vector<const float*>(count), std::vector<const float*>(count)};
        for (std::size_t j = 0; j < count; ++j)
          for (std::size_t half = 0; half < 2; ++half)
            rows[half][j] = outs + (half * count + j) * w;
        const auto row_at = [&](int y) {
          return y >= 0 && y < height ? in.data() + std::size_t(y) * w : zeros;
        };
        for (int y = y0; y < y1; y += 2) {
          const bool two = y + 1 < y1;
          for (std::size_t j = 0; j < count; ++j) {
            const FirKernel& kernel = kernels[j];
            const int rj = radius[j];
            for (int k = -rj; k <= rj + 1; ++k) window[std::size_t(k + rj)] = row_at(y + k);
            const float norm0 = kernel.norm_y[std::size_t(y)];
            if (two && rj <= kFixedFirRadii) {
              std::get<2>(kFixedFir)[rj - 1](window.data(), column[0], column[1], w,
                                             kernel.taps.data(), norm0,
                                             kernel.norm_y[std::size_t(y + 1)]);
            } else {
              fir_column_row(window.data(), column[0], w, kernel.taps.data(), rj, norm0);
              if (two)
                fir_column_row(window.data() + 1, column[1], w, kernel.taps.data(), rj,
                               kernel.norm_y[std::size_t(y + 1)]);
            }
            for (std::size_t half = 0; half < (two ? 2u : 1u); ++half)
              fir_row(column[half], outs + (half * count + j) * w, w, kernel.taps.data(), rj,
                      kernel.norm_x.data());
          }
          row_fn(y, rows[0].data());
          if (two) row_fn(y + 1, rows[1].data());
        }
      },
      kFirStrip);
}

void fir_convolve(std::span<const float> in, std::span<float> out, int width, int height,
                  std::span<const float> taps, std::span<const float> norm_x,
                  std::span<const float> norm_y) {
  const FirKernel kernel{std::vector<float>(taps.begin(), taps.end()),
                         std::vector<float>(norm_x.begin(), norm_x.end()),
                         std::vector<float>(norm_y.begin(), norm_y.end())};
  const std::size_t w = std::size_t(width);
  fir_rows(in, width, height, std::span<const FirKernel>(&kernel, 1),
           [&](int y, const float* const* rows) {
             std::copy_n(rows[0], w, out.data() + std::size_t(y) * w);
           });
}

FirKernel fir_kernel(int width, int height, double sigma) {
  const int radius = std::min(gaussian_radius(sigma, 4.0), std::max(width, height));
  const std::vector<double> taps_d = gaussian_taps(sigma, radius);
  const std::vector<double> nx = inside_norm(width, taps_d), ny = inside_norm(height, taps_d);
  return {std::vector<float>(taps_d.begin(), taps_d.end()),
          std::vector<float>(nx.begin(), nx.end()), std::vector<float>(ny.begin(), ny.end())};
}

void fir_blur(std::span<const float> in, std::span<float> out, int width, int height,
              double sigma) {
  const FirKernel k = fir_kernel(width, height, sigma);
  fir_convolve(in, out, width, height, k.taps, k.norm_x, k.norm_y);
}

}  // namespace darkroom::gaussian_detail
