// The fast paths' direct float FIR of gaussian_blur (see gaussian_blur.h for its accuracy and
// cost), also the decimated method's blur of its small planes.
#include "tonemap/gaussian_fir.h"

#include <algorithm>
#include <array>
#include <utility>

#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/gaussian_blur.h"

namespace darkroom::gaussian_detail {

namespace {

// Rows per task of the fused small-σ FIR. Each task keeps the last 2r + 1 horizontally filtered
// rows in a ring (in L2) for the vertical sums, and filters 2r halo rows more than it outputs.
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
  return std::pair{std::array{&fir_row_fixed<R + 1>...}, std::array{&fir_column_row_fixed<R + 1>...}};
}
constexpr auto kFixedFir = fir_tables(std::make_integer_sequence<int, kFixedFirRadii>{});

void fir_row(const float* padded, float* dst, std::size_t w, const float* taps, int radius,
             const float* norm) {
  if (radius <= kFixedFirRadii) return kFixedFir.first[radius - 1](padded, dst, w, taps, norm);
  fir_row_any(padded, dst, w, taps, radius, norm);
}

void fir_column_row(const float* const* rows, float* dst, std::size_t w, const float* taps,
                    int radius, float norm) {
  if (radius <= kFixedFirRadii) return kFixedFir.second[radius - 1](rows, dst, w, taps, norm);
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
  // Each input row is filtered horizontally by every kernel as soon as the widest needs it, so
  // kernel j's ring keeps its rows y − r_j … y + r_max: r_j + r_max + 1 of them (five kernels of
  // radius 1 … 7 on rows of 4960: 1.15 MB a thread; tiles of 1024 or 2048 columns, all in L2,
  // measured 2–5 ms slower on 16.8 Mpx: the FIR is bound by its arithmetic, not by L2).
  std::vector<std::size_t> ring_rows(count), ring_at(count);
  std::size_t ring_total = 0;
  for (std::size_t j = 0; j < count; ++j) {
    ring_rows[j] = std::size_t(radius[j] + r_max + 1);
    ring_at[j] = ring_total;
    ring_total += ring_rows[j] * w;
  }
  const std::size_t r = std::size_t(r_max);
  const int strips = (height + kFirStrip - 1) / kFirStrip;
  parallel_for_rows(
      strips,
      [&](int s0, int s1) {
        float* padded = thread_buffer(0, w + 2 * r).data();
        std::fill_n(padded, w + 2 * r, 0.0f);
        float* zeros = thread_buffer(1, w).data();
        std::fill_n(zeros, w, 0.0f);
        float* rings = thread_buffer(2, ring_total).data();
        float* outs = thread_buffer(3, count * w).data();
        const auto ring_row = [&](std::size_t j, int y) {
          return rings + ring_at[j] + std::size_t(y) % ring_rows[j] * w;
        };
        std::vector<const float*> window(2 * r + 1), rows(count);
        for (std::size_t j = 0; j < count; ++j) rows[j] = outs + j * w;
        for (int strip = s0; strip < s1; ++strip) {
          const int y0 = strip * kFirStrip, y1 = std::min(height, y0 + kFirStrip);
          int next = std::max(0, y0 - r_max);
          for (int y = y0; y < y1; ++y) {
            for (; next <= std::min(height - 1, y + r_max); ++next) {
              // One copy for every kernel, zeros on either side. (Filtering the interior straight
              // from `in`, padding only the ends, measured 0.5–1 ms slower a blur: the copy
              // streams the row into L1 for the 2r + 1 loads.)
              std::copy_n(in.data() + std::size_t(next) * w, w, padded + r);
              for (std::size_t j = 0; j < count; ++j) {
                if (next < y0 - radius[j]) continue;  // above this kernel's halo
                fir_row(padded + r, ring_row(j, next), w, kernels[j].taps.data(), radius[j],
                        kernels[j].norm_x.data());
              }
            }
            for (std::size_t j = 0; j < count; ++j) {
              const int rj = radius[j];
              for (int k = -rj; k <= rj; ++k)
                window[std::size_t(k + rj)] = (y + k >= 0 && y + k < height) ? ring_row(j, y + k) : zeros;
              fir_column_row(window.data(), outs + j * w, w, kernels[j].taps.data(), rj,
                             kernels[j].norm_y[std::size_t(y)]);
            }
            row_fn(y, rows.data());
          }
        }
      },
      /*grain=*/1);
}

void fir_convolve(std::span<const float> in, std::span<float> out, int width, int height,
                  std::span<const float> taps, std::span<const float> norm_x,
                  std::span<const float> norm_y) {
  const FirKernel kernel{std::vector<float>(taps.begin(), taps.end()),
                         std::vector<float>(norm_x.begin(), norm_x.end()),
                         std::vector<float>(norm_y.begin(), norm_y.end())};
  const std::size_t w = std::size_t(width);
  fir_rows(in, width, height, std::span<const FirKernel>(&kernel, 1),
           [&](int y, const float* const* rows) { std::copy_n(rows[0], w, out.data() + std::size_t(y) * w); });
}

FirKernel fir_kernel(int width, int height, double sigma) {
  const int radius = std::min(gaussian_radius(sigma, 4.0), std::max(width, height));
  const std::vector<double> taps_d = gaussian_taps(sigma, radius);
  const std::vector<double> nx = inside_norm(width, taps_d), ny = inside_norm(height, taps_d);
  return {std::vector<float>(taps_d.begin(), taps_d.end()), std::vector<float>(nx.begin(), nx.end()),
          std::vector<float>(ny.begin(), ny.end())};
}

void fir_blur(std::span<const float> in, std::span<float> out, int width, int height,
              double sigma) {
  const FirKernel k = fir_kernel(width, height, sigma);
  fir_convolve(in, out, width, height, k.taps, k.norm_x, k.norm_y);
}

}  // namespace darkroom::gaussian_detail
