// The decimated method's large-σ blur at reduced resolution (gaussian_blur.h: what it computes,
// its accuracy and its cost).
//
// THE ALGORITHM, along one axis (the 2-D blur is its separable product), for F = 2^L:
//   1. decimate L times: c_(l+1)(j) = Σ_k b(k) c_l(2j + k), b = [1 4 6 4 1] / 16, zero outside;
//   2. blur c_L with a coarse kernel t (zero outside, no renormalisation);
//   3. upsample: u(x) = Σ_j B4(x / F − j) c'_L(j), B4 the quartic B-spline;
//   4. renormalise: out = u / u₁, u₁ the same chain applied to the image's indicator (one inside,
//      zero outside) — the border rule of gaussian_blur.h with the chain's kernel in place of the
//      Gaussian. The image is a rectangle, so u₁ = u₁x(x) · u₁y(y), computed once per axis.
// The chain's kernel is made Gaussian to fourth order. Cumulants add under convolution: b at
// level l brings variance 4^l and fourth cumulant −16^l / 2; B4 brings 5F²/12 and −F⁴/24 at every
// phase x mod F (a B-spline of degree 4 reproduces the moments up to the fourth at any phase, so
// no output pixel is blurred differently from its neighbour); t brings the rest of σ² and the
// opposite of the others' fourth cumulant: t(k) = exp(−k²/2s²) (1 + β He4(k/s)) (an Edgeworth
// term), s and β solved on the taps to ±4.5s. What remains is the chain's sixth and higher
// cumulants and the aliasing of the decimation, both small once σ / F >= 1.25 (gaussian_blur.h).
//
// Each level's plane holds the cells −kMargin … m_l − 1 + kMargin of each axis, with
// m_l = ceil(n / 2^l): three cells each side hold every nonzero value of the zero-padded chain
// and every cell the upsampler reads, so the chain is exact zero padding without a branch on the
// borders.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <span>
#include <utility>
#include <vector>

#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/gaussian_fir.h"

namespace darkroom::gaussian_detail {

namespace {

constexpr int kMargin = 3;
// F <= 8: the upsampler's 8 lanes then hold whole groups of phases.
constexpr int kMaxLevels = 3;
// The coarse kernel's radius, ceil(4.5 s) coarse pixels (its tail beyond: 7e-6 of the mass).
constexpr double kCoarseTruncation = 4.5;
// [1 4 6 4 1] / 16, exact in float: centre, ±1, ±2.
constexpr float kB0 = 0.375f, kB1 = 0.25f, kB2 = 0.0625f;
// Upsampling taps: output x = qF + p takes the coarse cells q − 2 … q + 3 (at most 5 nonzero).
constexpr int kUpTaps = 6;

int level_cells(int n, int level) { return level == 0 ? n : ((n - 1) >> level) + 1 + 2 * kMargin; }
int level_origin(int level) { return level == 0 ? 0 : -kMargin; }

// The quartic B-spline, support |u| < 2.5.
double bspline4(double u) {
  u = std::abs(u);
  const auto p4 = [](double v) { return v > 0 ? v * v * v * v : 0.0; };
  return (p4(2.5 - u) - 5 * p4(1.5 - u) + 10 * p4(0.5 - u)) / 24;
}

// up[p · kUpTaps + k] = B4(p / F − (k − 2)): the weight of cell q − 2 + k for x = qF + p.
std::vector<double> upsampling_weights(int levels) {
  const int f = 1 << levels;
  std::vector<double> up(std::size_t(f) * kUpTaps);
  for (int p = 0; p < f; ++p)
    for (int k = 0; k < kUpTaps; ++k)
      up[std::size_t(p * kUpTaps + k)] = bspline4(double(p) / f - (k - 2));
  return up;
}

// The coarse kernel t(0 … r) (see the top of the file), normalised to sum 1.
std::vector<float> coarse_taps(double sigma, int levels, int max_radius) {
  const double f2 = double(1 << (2 * levels)), f4 = f2 * f2;
  const double var = (sigma * sigma - (f2 - 1) / 3 - 5 * f2 / 12) / f2;  // > 0 for σ / F >= 1
  const double kurtosis = ((f4 - 1) / 30 + f4 / 24) / f4;                // κ4 target, coarse units
  // Solved on the whole kernel; taps past max_radius (the plane's size) never meet two cells.
  // Far wider than the plane the kernel is flat over it, whatever its shape: not worth solving.
  const int full = std::max(1, int(std::ceil(kCoarseTruncation * std::sqrt(var))));
  const bool flat = full > 4 * std::max(1, max_radius);
  const int radius = flat ? std::max(1, max_radius) : full;
  std::vector<double> t(std::size_t(radius) + 1);
  const auto fill = [&](double s2, double beta) {
    double sum = 0, m2 = 0, m4 = 0;
    for (int k = 0; k <= radius; ++k) {
      const double z2 = double(k) * k / s2;
      const double v = std::exp(-z2 / 2) * (1 + beta * (z2 * z2 - 6 * z2 + 3));
      t[std::size_t(k)] = v;
      const double both = k == 0 ? v : 2 * v;
      sum += both, m2 += both * k * k, m4 += both * double(k) * k * k * k;
    }
    m2 /= sum, m4 /= sum;
    return std::pair{m2, m4 - 3 * m2 * m2};
  };
  double s2 = var, beta = 0;
  for (int it = 0; it < (flat ? 0 : 40); ++it) {
    const auto [m2, k4] = fill(s2, beta);
    s2 += var - m2;
    beta += (kurtosis - k4) / (24 * s2 * s2);
    if (!(s2 > 0) || !(std::abs(beta) < 0.1)) break;  // unreachable moments (a tiny image)
  }
  const auto [m2, k4] = fill(s2, beta);
  if (flat || !(std::abs(m2 - var) < 1e-6 * var) ||
      !(std::abs(k4 - kurtosis) < 1e-3 * kurtosis + 1e-9))
    fill(var, 0.0);  // the plain sampled Gaussian
  double sum = t[0];
  for (int k = 1; k <= radius; ++k) sum += 2 * t[std::size_t(k)];
  std::vector<float> taps(std::size_t(std::min(radius, std::max(1, max_radius))) + 1);
  for (std::size_t k = 0; k < taps.size(); ++k) taps[k] = float(t[k] / sum);
  return taps;
}

// u₁ of one axis of n pixels (the chain applied to ones, in double), as 1 / u₁ in float.
std::vector<float> axis_norm(int n, int levels, const std::vector<float>& taps,
                             const std::vector<double>& up) {
  const double b[5] = {kB2, kB1, kB0, kB1, kB2};
  std::vector<double> c(std::size_t(n), 1.0);
  for (int l = 0; l < levels; ++l) {
    const int src_origin = level_origin(l), cells = level_cells(n, l + 1);
    std::vector<double> d(std::size_t(cells), 0.0);
    for (int j = 0; j < cells; ++j)
      for (int k = -2; k <= 2; ++k) {
        const int i = 2 * (j - kMargin) + k - src_origin;
        if (i >= 0 && i < int(c.size())) d[std::size_t(j)] += b[k + 2] * c[std::size_t(i)];
      }
    c.swap(d);
  }
  const int cells = int(c.size()), radius = int(taps.size()) - 1;
  std::vector<double> blurred(c.size(), 0.0);
  for (int j = 0; j < cells; ++j)
    for (int k = std::max(-radius, -j); k <= std::min(radius, cells - 1 - j); ++k)
      blurred[std::size_t(j)] += double(taps[std::size_t(std::abs(k))]) * c[std::size_t(j + k)];
  std::vector<float> norm(static_cast<std::size_t>(n));
  for (int x = 0; x < n; ++x) {
    const int q = x >> levels, p = x & ((1 << levels) - 1);
    double u = 0;
    for (int k = 0; k < kUpTaps; ++k)
      u += up[std::size_t(p * kUpTaps + k)] * blurred[std::size_t(q + k - 2 + kMargin)];
    norm[std::size_t(x)] = float(1.0 / u);
  }
  return norm;
}

// ---- THE SCHEDULE ---------------------------------------------------------------------------
// Each pass is one parallel_for_rows over output rows, its hot loops DARKROOM_PIXEL_KERNELs.
// Decimation reads the full-resolution plane once (five rows per output row, from cache);
// upsampling writes it once. Measured costs: gaussian_blur.h.

// A level's plane: cell (cx, cy) at data[(cy − origin) · width + (cx − origin)].
struct Plane {
  const float* data;
  int width, height, origin;
};

// dst = b(0) r2 + b(1) (r1 + r3) + b(2) (r0 + r4) over five rows of n floats.
DARKROOM_PIXEL_KERNEL
void decimate_vertical(const float* const* rows, float* __restrict dst, std::size_t n) {
  const float* __restrict r0 = rows[0];
  const float* __restrict r1 = rows[1];
  const float* __restrict r2 = rows[2];
  const float* __restrict r3 = rows[3];
  const float* __restrict r4 = rows[4];
  for (std::size_t x = 0; x < n; ++x)
    dst[x] = kB0 * r2[x] + kB1 * (r1[x] + r3[x]) + kB2 * (r0[x] + r4[x]);
}

// dst[j] = b(0) p[2j] + b(1) (p[2j − 1] + p[2j + 1]) + b(2) (p[2j − 2] + p[2j + 2]).
DARKROOM_PIXEL_KERNEL
void decimate_horizontal(const float* __restrict p, float* __restrict dst, std::size_t cells) {
  for (std::size_t j = 0; j < cells; ++j) {
    const float* s = p + 2 * j;
    dst[j] = kB0 * s[0] + kB1 * (s[-1] + s[1]) + kB2 * (s[-2] + s[2]);
  }
}

// One halving: src (any level) → dst (the next level, origin −kMargin).
void decimate(const Plane& src, float* dst, int dst_width, int dst_height) {
  const std::size_t src_w = std::size_t(src.width), dst_w = std::size_t(dst_width);
  // The vertical sums of a row, placed so that pad[c + 8] holds source cell c; the cells the
  // horizontal pass reads, −8 … 2 dst_width − 6, outside the source are zeros.
  const std::size_t pad_len = 2 * dst_w + 3, first = std::size_t(src.origin + 8);
  parallel_for_rows(dst_height, [&](int j0, int j1) {
    float* pad = thread_buffer(0, pad_len).data();
    std::fill_n(pad, first, 0.0f);
    std::fill(pad + first + src_w, pad + pad_len, 0.0f);
    float* zeros = thread_buffer(1, src_w).data();
    std::fill_n(zeros, src_w, 0.0f);
    for (int j = j0; j < j1; ++j) {
      const float* rows[5];
      for (int k = -2; k <= 2; ++k) {
        const int r = 2 * (j - kMargin) + k - src.origin;
        rows[k + 2] = r >= 0 && r < src.height ? src.data + std::size_t(r) * src_w : zeros;
      }
      decimate_vertical(rows, pad + first, src_w);
      decimate_horizontal(pad + 2, dst + std::size_t(j) * dst_w, dst_w);
    }
  });
}

// dst = Σ_k w[k] rows[k] over five rows of n floats.
DARKROOM_PIXEL_KERNEL
void upsample_vertical(const float* const* rows, const float* w, float* __restrict dst,
                       std::size_t n) {
  const float* __restrict r0 = rows[0];
  const float* __restrict r1 = rows[1];
  const float* __restrict r2 = rows[2];
  const float* __restrict r3 = rows[3];
  const float* __restrict r4 = rows[4];
  const float w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3], w4 = w[4];
  for (std::size_t x = 0; x < n; ++x)
    dst[x] = w0 * r0[x] + w1 * r1[x] + w2 * r2[x] + w3 * r3[x] + w4 * r4[x];
}

using Lanes = float __attribute__((vector_size(8 * sizeof(float))));
using Index = int __attribute__((vector_size(8 * sizeof(int))));

// The B4 weights by output phase p = x mod F: x = qF + p is Σ_j w[p][j] · cell(q − 2 + k0[p] + j),
// j = 0 … 4 (k0 = 0 for p / F < 1/2, else 1: the five nonzero of the six taps).
struct PhaseWeights {
  float w[8][5];
  int k0[8];
};

// 8 vectors of F = 2^L phases → 8F consecutive outputs, times nx (out[i] = ph[i mod F][i / F]).
template <int L>
[[gnu::always_inline]] inline void interleave_store(const Lanes* ph, float* __restrict out,
                                                    const float* __restrict nx) {
  Lanes v[1 << L];
  if constexpr (L == 1) {
    v[0] = __builtin_shuffle(ph[0], ph[1], Index{0, 8, 1, 9, 2, 10, 3, 11});
    v[1] = __builtin_shuffle(ph[0], ph[1], Index{4, 12, 5, 13, 6, 14, 7, 15});
  } else {
    static_assert(L == 2, "F = 8 is upsampled by broadcasts");
    const Lanes a = __builtin_shuffle(ph[0], ph[1], Index{0, 8, 1, 9, 2, 10, 3, 11});
    const Lanes b = __builtin_shuffle(ph[2], ph[3], Index{0, 8, 1, 9, 2, 10, 3, 11});
    const Lanes c = __builtin_shuffle(ph[0], ph[1], Index{4, 12, 5, 13, 6, 14, 7, 15});
    const Lanes d = __builtin_shuffle(ph[2], ph[3], Index{4, 12, 5, 13, 6, 14, 7, 15});
    v[0] = __builtin_shuffle(a, b, Index{0, 1, 8, 9, 2, 3, 10, 11});
    v[1] = __builtin_shuffle(a, b, Index{4, 5, 12, 13, 6, 7, 14, 15});
    v[2] = __builtin_shuffle(c, d, Index{0, 1, 8, 9, 2, 3, 10, 11});
    v[3] = __builtin_shuffle(c, d, Index{4, 5, 12, 13, 6, 7, 14, 15});
  }
  for (int i = 0; i < (1 << L); ++i) {
    Lanes n;
    std::memcpy(&n, nx + 8 * i, sizeof n);
    v[i] = v[i] * n;
    std::memcpy(out + 8 * i, &v[i], sizeof v[i]);
  }
}

// out[x] = nx[x] · Σ_j w[p][j] row[q − 2 + k0[p] + j + kMargin] (x = qF + p), F = 2 or 4: each
// phase for 8 consecutive q from contiguous loads, then interleaved (8F outputs at a time).
// Measured on 16.8 Mpx against 8 outputs of mixed phases gathered by one shuffle per tap: the
// whole upsampling 3.4 → 2.8 ms (F = 2), 2.9 → 2.2 ms (F = 4); writing the plane alone is ~1.3.
template <int L>
DARKROOM_PIXEL_KERNEL void upsample_phases(const float* __restrict row, float* __restrict out,
                                           std::size_t w, const PhaseWeights& pw,
                                           const float* __restrict nx) {
  constexpr std::size_t f = std::size_t(1) << L;
  Lanes wv[f][5];  // the weights broadcast once; k0 = 2p < F ? 0 : 1 (PhaseWeights)
  for (std::size_t p = 0; p < f; ++p)
    for (int j = 0; j < 5; ++j) wv[p][j] = Lanes{} + pw.w[p][j];
  std::size_t q0 = 0;
  for (; (q0 + 8) * f <= w; q0 += 8) {
    Lanes ph[f];
    for (std::size_t p = 0; p < f; ++p) {
      const float* s = row + q0 + (2 * p < f ? 0 : 1) + (kMargin - 2);
      Lanes v;
      std::memcpy(&v, s, sizeof v);
      Lanes acc = wv[p][0] * v;
      for (int j = 1; j < 5; ++j) {
        std::memcpy(&v, s + j, sizeof v);
        acc = acc + wv[p][j] * v;
      }
      ph[p] = acc;
    }
    interleave_store<L>(ph, out + q0 * f, nx + q0 * f);
  }
  for (std::size_t x = q0 * f; x < w; ++x) {  // the same sums in the same order
    const std::size_t p = x & (f - 1);
    const float* s = row + (x >> L) + std::size_t(pw.k0[p] + kMargin - 2);
    float acc = pw.w[p][0] * s[0];
    for (int j = 1; j < 5; ++j) acc = acc + pw.w[p][j] * s[j];
    out[x] = acc * nx[x];
  }
}

// F = 8: the eight phases of one q are the lanes, each of the six cells broadcast:
// out[8q + p] = nx · Σ_k W_k[p] row[q − 2 + k + kMargin] (W_k[p] = 0 outside p's five taps).
DARKROOM_PIXEL_KERNEL
void upsample_lanes(const float* __restrict row, float* __restrict out, std::size_t w,
                    const PhaseWeights& pw, const float* __restrict nx) {
  Lanes wk[kUpTaps];
  for (int k = 0; k < kUpTaps; ++k)
    for (int p = 0; p < 8; ++p) {
      const int j = k - pw.k0[p];
      wk[k][p] = j >= 0 && j < 5 ? pw.w[p][j] : 0.0f;
    }
  std::size_t q = 0;
  for (; (q + 1) * 8 <= w; ++q) {
    const float* s = row + q + (kMargin - 2);
    Lanes acc = wk[0] * s[0];
    for (int k = 1; k < kUpTaps; ++k) acc = acc + wk[k] * s[k];
    Lanes n;
    std::memcpy(&n, nx + 8 * q, sizeof n);
    acc = acc * n;
    std::memcpy(out + 8 * q, &acc, sizeof acc);
  }
  for (std::size_t x = 8 * q; x < w; ++x) {  // the same sums in the same order
    const float* s = row + (x >> 3) + (kMargin - 2);
    const std::size_t p = x & 7;
    float acc = wk[0][p] * s[0];
    for (int k = 1; k < kUpTaps; ++k) acc = acc + wk[k][p] * s[k];
    out[x] = acc * nx[x];
  }
}

using UpsampleRow = void (*)(const float*, float*, std::size_t, const PhaseWeights&, const float*);
constexpr UpsampleRow kUpsampleRow[kMaxLevels] = {&upsample_phases<1>, &upsample_phases<2>,
                                                  &upsample_lanes};

// The blurred coarse plane → out (width × height), renormalised by nx[x] · ny[y].
void upsample(const Plane& coarse, std::span<float> out, int width, int height, int levels,
              const std::vector<double>& up, const std::vector<float>& nx,
              const std::vector<float>& ny) {
  const int f = 1 << levels;
  PhaseWeights pw{};
  for (int p = 0; p < f; ++p) {
    pw.k0[p] = 2 * p < f ? 0 : 1;
    for (int j = 0; j < 5; ++j) pw.w[p][j] = float(up[std::size_t(p * kUpTaps + pw.k0[p] + j)]);
  }
  const std::size_t cw = std::size_t(coarse.width), w = std::size_t(width);
  const UpsampleRow row_kernel = kUpsampleRow[levels - 1];
  parallel_for_rows(height, [&](int y0, int y1) {
    float* tmp = thread_buffer(0, cw + 16).data();
    std::fill_n(tmp + cw, 16, 0.0f);  // read by the last window, weighted 0
    for (int y = y0; y < y1; ++y) {
      const int q = y >> levels, p = y & (f - 1);
      const float* rows[5];
      float wy[5];
      for (int j = 0; j < 5; ++j) {
        rows[j] = coarse.data + std::size_t(q + pw.k0[p] + j - 2 + kMargin) * cw;
        wy[j] = float(up[std::size_t(p * kUpTaps + pw.k0[p] + j)] * double(ny[std::size_t(y)]));
      }
      upsample_vertical(rows, wy, tmp, cw);
      row_kernel(tmp, out.data() + std::size_t(y) * w, w, pw, nx.data());
    }
  });
}

}  // namespace

int decimation_levels(double sigma, double min_coarse_sigma) {
  int levels = 0;
  while (levels < kMaxLevels && sigma / double(2 << levels) >= min_coarse_sigma) ++levels;
  return levels;
}

namespace {

// Where the planes lie in decimated_blur's `planes`: level l (1 … kMaxLevels) at offset[l], then
// the blurred coarse plane (at most the size of level 1).
struct PlaneLayout {
  int width[kMaxLevels + 1], height[kMaxLevels + 1];
  std::size_t offset[kMaxLevels + 1], blurred, total;
};

PlaneLayout plane_layout(int width, int height) {
  PlaneLayout p{};
  std::size_t at = 0;
  for (int l = 0; l <= kMaxLevels; ++l) {
    p.width[l] = level_cells(width, l), p.height[l] = level_cells(height, l);
    if (l == 0) continue;
    p.offset[l] = at;
    at += std::size_t(p.width[l]) * std::size_t(p.height[l]);
  }
  p.blurred = at;
  p.total = at + std::size_t(p.width[1]) * std::size_t(p.height[1]);
  return p;
}

}  // namespace

std::size_t decimated_planes_size(int width, int height) {
  return plane_layout(width, height).total;
}

void decimated_blur(std::span<const float> in, std::span<float> out, int width, int height,
                    double sigma, int levels, std::span<float> planes, int& built) {
  const PlaneLayout layout = plane_layout(width, height);
  const auto level = [&](int l) {
    return l == 0 ? Plane{in.data(), width, height, 0}
                  : Plane{planes.data() + layout.offset[l], layout.width[l], layout.height[l],
                          -kMargin};
  };
  for (int l = built + 1; l <= levels; ++l)
    decimate(level(l - 1), planes.data() + layout.offset[l], layout.width[l], layout.height[l]);
  built = std::max(built, levels);
  const Plane coarse = level(levels);
  const std::size_t coarse_size = std::size_t(coarse.width) * std::size_t(coarse.height);
  const std::vector<float> taps = coarse_taps(sigma, levels, std::max(coarse.width, coarse.height));
  float* blurred = planes.data() + layout.blurred;
  fir_convolve(std::span<const float>(coarse.data, coarse_size),
               std::span<float>(blurred, coarse_size), coarse.width, coarse.height, taps,
               std::vector<float>(std::size_t(coarse.width), 1.0f),
               std::vector<float>(std::size_t(coarse.height), 1.0f));

  const std::vector<double> up = upsampling_weights(levels);
  upsample(Plane{blurred, coarse.width, coarse.height, -kMargin}, out, width, height, levels, up,
           axis_norm(width, levels, taps, up), axis_norm(height, levels, taps, up));
}

}  // namespace darkroom::gaussian_detail
