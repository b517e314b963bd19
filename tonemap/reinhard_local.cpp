// Reinhard et al. 2002, local dodging-and-burning operator. See reinhard_local.h.
#include "tonemap/reinhard_local.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"

namespace darkroom {

namespace {

void validate(const ReinhardLocalParams& p) {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(p.key)) fail("reinhard-local: key must be > 0 (got {})", p.key);
  if (!std::isfinite(p.phi) || std::abs(p.phi) > 100)
    fail("reinhard-local: phi must be in [-100, 100] (got {})", p.phi);
  if (!positive(p.epsilon)) fail("reinhard-local: epsilon must be > 0 (got {})", p.epsilon);
  if (!(p.epsilon_band >= 0 && p.epsilon_band < 1))  // also rejects NaN
    fail("reinhard-local: --epsilon-band must be in [0, 1) (got {})", p.epsilon_band);
  // 64 scales is already 1.6^63 ≈ 7e12 px; the cap keeps the chosen index in 6 bits.
  if (p.scales < 1 || p.scales > 64)
    fail("reinhard-local: scales must be in 1 … 64 (got {})", p.scales);
  if (!(p.fast.min_coarse_sigma >= 1 && std::isfinite(p.fast.min_coarse_sigma)))
    fail("reinhard-local: the blur's min_coarse_sigma must be >= 1 (got {})",
         p.fast.min_coarse_sigma);
  if (!positive(p.first_scale))
    fail("reinhard-local: first scale must be > 0 px (got {})", p.first_scale);
  if (!(p.scale_ratio > 1) || !std::isfinite(p.scale_ratio))
    fail("reinhard-local: scale ratio must be > 1 (got {})", p.scale_ratio);
  if (!positive(p.alpha1) || !positive(p.alpha2))
    fail("reinhard-local: alpha1 and alpha2 must be > 0 (got {}, {})", p.alpha1, p.alpha2);
  if (p.white && !positive(*p.white)) fail("reinhard-local: Lwhite must be > 0 (got {})", *p.white);
  if (!(p.fast.direct_below_sigma >= 0)) fail("reinhard-local: direct-below-sigma must be >= 0");
}

// Two σ that differ only by rounding of s·ratio name the same Gaussian (V2(s_i) = V1(s_i+1)).
bool same_sigma(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(a, b); }

// Eq. 8 with a transition band (reinhard_local.h). Derivation. With pass indicators P_i =
// [|V_i| < ε], i = 1 … N, the paper's V1(s_m) is V1 of the last scale before the first failure,
// s_1 when s_1 or s_2 fails, s_N when none fails. Unrolled from the top as a Horner scheme,
//   Y_N = V1_N,  Y_j = (1 − P_(j+1)) V1_j + P_(j+1) Y_(j+1)  (j = N−1 … 1),
//   V1(s_m) = (1 − P_1) V1_1 + P_1 Y_1 = (1 − P_1 P_2) V1_1 + P_1 P_2 Y_2,
// Y_j being "V1(s_m) given that the scan reached s_j". Replacing P_i by the pass weights p_i in
// [0, 1] as independent coins makes every step an expectation, so the same recurrence on the p_i
// gives E[V1(s_m)] = Σ_j (o_j − o_(j+1)) V1_j with o_j = p_1 ⋯ p_j (o_1 = 1, o_(N+1) = 0): each
// V1_j weighted by the chance that the scan stops right after s_j. Scanning downwards, each step
// needs only Y_(j+1) and p_(j+1) from the step before and V1_j, V2_j of its own: two planes of
// state (Y in the V1 plane, p in 10 bits), where the upward form x_k = x_(k−1) + o_k (V1_k −
// V1_(k−1)) would need V1_(k−1) next to the three blur planes (one of them the recursive
// filter's scratch): a fourth float plane, +67 MB on 16.8 Mpx. With every p in {0, 1} the
// blends are selections, (1 − 0)·a + 0·b = a and 0·a + 1·b = b: the hard rule bit for bit.
//
// State per pixel between the scans, 16 bits: p of the scale above, q = round(1023 p) in bits
// 0–9 (0 and 1023 exact, so β = 0 stays exact; the rounding moves Y by at most 2^-11 of |V1_j −
// Y_(j+1)|), and the index m of the hard rule (|V| < ε: the paper's s_m) in bits 10–15.
// Downwards, m is "last write wins": a failing s_i sets m = i − 1 (0 for s_1), and the smallest
// failing scale writes last. No pixel can stop the scan early, so all N scales are always scanned.
constexpr int kPassBits = 10;
constexpr std::uint16_t kPassMask = (1u << kPassBits) - 1;
constexpr float kPassOne = float(kPassMask);  // q of p = 1
constexpr float kPassUnit = 1.0f / kPassOne;  // 1023 · kPassUnit rounds to exactly 1 in float

// Eqs. 7–8 for n pixels at the scales base + kCount − 1 … base (0-based), downwards, in one
// loop over the pixels: Y, the pass weight of the scale above and m stay in registers from one
// scale to the next. centre[i], surround[i]: V1 and V2 of scale base + i. kTop: the group's
// highest scale is the top one (Y and the state are written without being read: no
// initialising pass); kBottom: the group ends at s_1, which applies eq. 8's "s_1 whatever it
// says". Branch-free so it vectorises; |V| is never formed: |V| < ε is tested as
// |V1 − V2| < ε (2^φ a/s² + V1) (the bracket b is > 0), and the band's
//   p = clamp((ε(1+β) − |V|) / (2βε), 0, 1) = clamp((ε(1+β)·b − |V1 − V2|) / (2βε·b), 0, 1).
// kBand false is β = 0: the hard comparison, no division.
struct ScanScales {
  const float* const* centre;
  const float* const* surround;
  const float* bias;
  float eps, eps_high, band_width;
  int base;
};

template <int kCount, bool kBand, bool kTop, bool kBottom>
[[gnu::always_inline]] inline void scan_pixels(const ScanScales& g, float* __restrict y,
                                               std::uint16_t* __restrict state, std::size_t k0,
                                               std::size_t k1) {
  const float *c1[kCount], *c2[kCount];
  float bias[kCount];
  std::uint16_t stop_here[kCount];  // m where scale base + i fails
  for (int i = 0; i < kCount; ++i) {
    c1[i] = g.centre[i], c2[i] = g.surround[i], bias[i] = g.bias[i];
    stop_here[i] = std::uint16_t(std::max(g.base + i - 1, 0) << kPassBits);
  }
  const auto top_m = std::uint16_t((g.base + kCount - 1) << kPassBits);
  const float eps = g.eps, eps_high = g.eps_high, band_width = g.band_width;
  for (std::size_t k = k0; k < k1; ++k) {
    float y_k = 0.0f, above = 0.0f, p = 0.0f;  // above: p_(i+1), as the state keeps it
    std::uint16_t m = 0, q = 0;
    if constexpr (!kTop) {
      const std::uint16_t was = state[k];
      above = float(was & kPassMask) * kPassUnit;
      m = std::uint16_t(was & ~kPassMask);
      y_k = y[k];
    }
#pragma GCC unroll 8  // unrolled before vectorising, so that the loop over k vectorises
    for (int i = kCount - 1; i >= 0; --i) {
      // V1 of a recursive filter may undershoot 0 by rounding next to huge contrasts.
      const float v1 = std::max(c1[i][k], 0.0f), v2 = std::max(c2[i][k], 0.0f);
      const float b = bias[i] + v1, d = std::abs(v1 - v2);  // eq. 7: V = (V1 − V2) / b
      const bool pass = d < eps * b;                        // eq. 8, the paper's test
      if constexpr (kBand) {
        p = std::min(std::max((eps_high * b - d) / (band_width * b), 0.0f), 1.0f);
      } else {
        p = pass ? 1.0f : 0.0f;
      }
      if (kTop && i == kCount - 1) {
        y_k = v1;  // Y_N = V1_N
        m = top_m;
      } else if (kBottom && i == 0) {
        const float reach = p * above;  // p_1 p_2: s_1 is taken unless the scan goes past s_2
        y_k = (1.0f - reach) * v1 + reach * y_k;
      } else {
        y_k = (1.0f - above) * v1 + above * y_k;  // Y_i = (1 − p_(i+1)) V1_i + p_(i+1) Y_(i+1)
      }
      m = pass ? m : stop_here[i];
      q = std::uint16_t(std::int32_t(p * kPassOne + 0.5f));  // p for the scale below
      above = float(q) * kPassUnit;
    }
    y[k] = y_k;
    state[k] = std::uint16_t(m | q);
  }
}

// Whether any pixel of [k0, k1) is inside the band at any of the scales, where p is fractional:
// 0 < ε(1+β)·b − |V1 − V2| < 2βε·b. Outside it the band's p is the hard rule's 0 or 1 (the
// clamped quotient is exactly 0 or 1: a quotient >= 1 rounds to >= 1), so such pixels take the
// kBand = false loop, bit for bit the same without the division, which bounds the band's loop:
// one scale of a row in L1 takes 0.25 ns a pixel with it, 0.13 without (one core here).
template <int kCount>
[[gnu::always_inline]] inline bool any_in_band(const ScanScales& g, std::size_t k0,
                                               std::size_t k1) {
  const float *c1[kCount], *c2[kCount];
  float bias[kCount];
  for (int i = 0; i < kCount; ++i) c1[i] = g.centre[i], c2[i] = g.surround[i], bias[i] = g.bias[i];
  const float eps_high = g.eps_high, band_width = g.band_width;
  int in_band = 0;  // an integer sum: GCC vectorises it, not a reduction of bools
  for (std::size_t k = k0; k < k1; ++k) {
    bool here = false;
#pragma GCC unroll 8
    for (int i = 0; i < kCount; ++i) {
      const float v1 = std::max(c1[i][k], 0.0f), v2 = std::max(c2[i][k], 0.0f);
      const float b = bias[i] + v1, slack = eps_high * b - std::abs(v1 - v2);
      here |= (slack > 0.0f) & (slack < band_width * b);
    }
    in_band += here;
  }
  return in_band > 0;
}

// Pixels per block of the band's check: a block with no pixel in the band skips the division.
constexpr std::size_t kBandBlock = 64;

template <int kCount, bool kBand, bool kTop, bool kBottom>
DARKROOM_PIXEL_KERNEL void scan_scales(const ScanScales& g, float* __restrict y,
                                       std::uint16_t* __restrict state, std::size_t n) {
  if constexpr (!kBand) {
    scan_pixels<kCount, false, kTop, kBottom>(g, y, state, 0, n);
  } else {
    for (std::size_t k0 = 0; k0 < n; k0 += kBandBlock) {
      const std::size_t k1 = std::min(n, k0 + kBandBlock);
      if (any_in_band<kCount>(g, k0, k1)) {
        scan_pixels<kCount, true, kTop, kBottom>(g, y, state, k0, k1);
      } else {
        scan_pixels<kCount, false, kTop, kBottom>(g, y, state, k0, k1);
      }
    }
  }
}

// Eq. 9 and the colour step for rows [y0, y1): out.RGB = in.RGB · Ld/Lw, with Ld/Lw =
// scale · (1 + L/Lwhite²) / (1 + V1) (no division by Lw; black stays black), alpha copied.
DARKROOM_PIXEL_KERNEL
void tone_map_rows(const Image& in, const float* __restrict lum, const float* __restrict v1,
                   float sc, float w2, int y0, int y1, float* __restrict ratio, Image& out) {
  const int width = in.width, channels = in.channels;
  for (int y = y0; y < y1; ++y) {
    const std::size_t row = std::size_t(y) * width;
    for (int x = 0; x < width; ++x) {
      const float l = lum[row + x];
      // The division unconditional, the select in a factor (L = 0 there, V1 >= 0: a finite
      // quotient times 0): GCC's AVX2 clone leaves a select of a quotient scalar.
      ratio[x] = (sc * (1.0f + l * w2) / (1.0f + v1[row + x])) * (l > 0 ? 1.0f : 0.0f);
    }
    scale_pixels(in.pixels.data() + row * channels, ratio, out.pixels.data() + row * channels,
                 width, channels);
  }
}

// L of rows [y0, y1) (eq. 2), with black, negative and non-finite luminance as 0: they must not
// spread through the blurs. Lw first (luminance_block: the same values as luminance()).
DARKROOM_PIXEL_KERNEL
void luminance_rows(const Image& image, const LuminanceWeights& weights, int y0, int y1,
                    float* __restrict lum) {
  const std::size_t w = std::size_t(image.width);
  for (int y = y0; y < y1; ++y)
    luminance_block(image.pixels.data() + std::size_t(y) * w * image.channels, image.channels, w,
                    weights, lum + std::size_t(y) * w);
}

DARKROOM_PIXEL_KERNEL
void scale_luminance(float* __restrict lum, std::size_t n, float sc) {
  for (std::size_t k = 0; k < n; ++k) {
    const float lw = lum[k];
    const float l = sc * lw;
    lum[k] = (lw > 0 && std::isfinite(l)) ? l : 0.0f;
  }
}

// Bits 10–15 of the state: the scale index m.
constexpr std::uint8_t scale_index(std::uint16_t state) { return std::uint8_t(state >> kPassBits); }

// Adds the pixels of each scale index m < scales in state[0, n) to h[m]. Up to 16 scales, one
// vectorised count per index over the row (in L1); more, four sets of scalar counters, so that
// runs of one m do not wait on the store of their own previous increment.
DARKROOM_PIXEL_KERNEL
void count_scales(const std::uint16_t* __restrict state, std::size_t n, std::size_t* __restrict h,
                  int scales) {
  if (scales <= 16) {
    for (int m = 0; m < scales; ++m) {
      std::uint32_t c = 0;
      for (std::size_t k = 0; k < n; ++k) c += scale_index(state[k]) == m;
      h[m] += c;
    }
    return;
  }
  std::uint32_t c[4][64] = {};
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4)
    for (std::size_t j = 0; j < 4; ++j) ++c[j][scale_index(state[k + j])];
  for (; k < n; ++k) ++c[0][scale_index(state[k])];
  for (std::size_t m = 0; m < 64; ++m) {
    const std::size_t sum = std::size_t(c[0][m]) + c[1][m] + c[2][m] + c[3][m];
    if (sum) h[m] += sum;
  }
}

// scan_scales for up to kMaxGroup scales at once: the FIR pass's run of scales goes in groups of
// kMaxGroup from the top (the last group ends at s_1); the other scales one at a time.
constexpr int kMaxGroup = 8;
using ScanScalesKernel = void (*)(const ScanScales&, float*, std::uint16_t*, std::size_t);
template <bool kBand, bool kTop, int... C>
constexpr std::array<ScanScalesKernel, sizeof...(C)> bottom_groups(
    std::integer_sequence<int, C...>) {
  return {&scan_scales<C + 1, kBand, kTop, true>...};
}
template <bool kBand, bool kTop>
ScanScalesKernel scan_scales_kernel(int count, bool bottom) {
  static constexpr auto kBottomGroups =
      bottom_groups<kBand, kTop>(std::make_integer_sequence<int, kMaxGroup>{});
  assert(count >= 1 && count <= kMaxGroup && (bottom || count == 1 || count == kMaxGroup));
  if (bottom) return kBottomGroups[std::size_t(count - 1)];
  return count == 1 ? &scan_scales<1, kBand, kTop, false>
                    : &scan_scales<kMaxGroup, kBand, kTop, false>;
}
ScanScalesKernel scan_scales_kernel(int count, bool band, bool top, bool bottom) {
  if (band)
    return top ? scan_scales_kernel<true, true>(count, bottom)
               : scan_scales_kernel<true, false>(count, bottom);
  return top ? scan_scales_kernel<false, true>(count, bottom)
             : scan_scales_kernel<false, false>(count, bottom);
}

// Eqs. 6–8 into caller-provided planes (see reinhard_local_adaptation): `work` holds three planes
// of n floats for the blurs, v1 and state n values each; everything is written before it is read.
// On return state holds each pixel's scale index m in bits 10–15, and `histogram` (empty, or
// params.scales zeros) the number of pixels of each m.
void adapt(std::span<const float> lum, int width, int height, const ReinhardLocalParams& params,
           std::span<float> work, std::span<float> v1_m, std::span<std::uint16_t> state,
           std::span<std::size_t> histogram = {}) {
  const std::size_t n = lum.size();
  assert(n == std::size_t(width) * std::size_t(height) && work.size() >= 3 * n);
  GaussianBlurSettings blur = params.fast;
  if (params.exact) blur.method = GaussianMethod::direct;
  std::span<float> centre = work.subspan(0, n), surround = work.subspan(n, n),
                   scratch = work.subspan(2 * n, n);
  // One set for the nine blurs: the decimated method's reduced planes are made once (bit for bit
  // the same as separate gaussian_blur calls).
  GaussianBlurSet blurs(lum, width, height, blur, scratch);
  auto blur_into = [&](double sigma, std::span<float> dst) { blurs.blur(sigma, dst); };

  // The scales and their Gaussians, as the paper scans them (s_(i+1) = s_i · ratio). Where α2 =
  // ratio · α1, V1 at s_i is the plane of V2 at s_(i−1): one blur serves both.
  const int scales = params.scales;
  std::vector<double> s(std::size_t(scales), params.first_scale);
  for (std::size_t i = 1; i < s.size(); ++i) s[i] = s[i - 1] * params.scale_ratio;
  auto sigma_c = [&](int i) { return reinhard_sigma(params.alpha1, s[std::size_t(i)]); };
  auto sigma_s = [&](int i) { return reinhard_sigma(params.alpha2, s[std::size_t(i)]); };
  auto centre_is_last_surround = [&](int i) {
    return i > 0 && !same_sigma(sigma_c(i - 1), sigma_s(i - 1)) &&
           same_sigma(sigma_c(i), sigma_s(i - 1));
  };
  auto sigma_v1 = [&](int i) { return centre_is_last_surround(i) ? sigma_s(i - 1) : sigma_c(i); };

  const double beta = params.epsilon_band;
  const float eps = float(params.epsilon), eps_high = float(params.epsilon * (1 + beta)),
              band_width = float(2 * beta * params.epsilon);
  const double two_phi_a = std::exp2(params.phi) * params.key;

  auto bias_of = [&](int i) {  // eq. 7
    return float(two_phi_a / (s[std::size_t(i)] * s[std::size_t(i)]));
  };
  // Pixels per scale index, from the state as the bottom scan leaves it (rows still in cache);
  // integer counts, so the per-thread sums add up the same in any order.
  tbb::enumerable_thread_specific<std::vector<std::size_t>> counts(histogram.size(), 0);
  auto count_row = [&](std::size_t b, std::size_t e) {
    if (histogram.empty()) return;
    std::vector<std::size_t>& h = counts.local();
    count_scales(state.data() + b, e - b, h.data(), scales);
  };

  // The small scales s_0 … s_fused whose V1 are all FIR blurs, each scale's V2 being its own V1
  // or the V1 of the scale above (α2 = ratio · α1), are scanned in one pass, row by row, straight
  // from the FIR's rows (GaussianBlurSet::fir_rows): their blurs write no plane and the scans read
  // none back (16.8 Mpx, 2 cores: the five FIRs and their scans 47 ms apart, 43.5 ms fused; the
  // FIRs are bound by their arithmetic, so the gain is only the planes' memory traffic).
  int fused = -1;
  for (int i = 0; i < scales && blurs.is_fir(sigma_v1(i)); ++i) {
    if (i > 0 && !same_sigma(sigma_c(i - 1), sigma_s(i - 1)) && !centre_is_last_surround(i)) break;
    fused = i;
  }

  if (fused < scales - 1) blur_into(sigma_v1(scales - 1), centre);
  for (int i = scales - 1; i >= 0; --i) {  // downwards: see the derivation above scan_scales
    const bool surround_is_centre = same_sigma(sigma_c(i), sigma_s(i));
    if (i == scales - 1 && !surround_is_centre) blur_into(sigma_s(i), surround);
    if (i == fused) break;  // scales fused … 0 below, in one pass
    const float* c1 = centre.data();
    const float* c2 = surround_is_centre ? centre.data() : surround.data();
    const float bias = bias_of(i);
    const ScanScalesKernel kernel = scan_scales_kernel(1, beta > 0, i == scales - 1, i == 0);
    parallel_for_rows(height, [&](int y0, int y1) {
      const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
      const float *centre_rows = c1 + b, *surround_rows = c2 + b;
      const ScanScales scan{&centre_rows, &surround_rows, &bias, eps, eps_high, band_width, i};
      kernel(scan, v1_m.data() + b, state.data() + b, e - b);
      if (i == 0) count_row(b, e);
    });
    if (i == 0) break;
    if (centre_is_last_surround(i)) {
      std::swap(centre, surround);  // V2 at s_(i−1) is V1 at s_i (α2 = ratio · α1)
    } else if (!same_sigma(sigma_c(i - 1), sigma_s(i - 1))) {
      blur_into(sigma_s(i - 1), surround);
    }
    if (i - 1 != fused) blur_into(sigma_v1(i - 1), centre);
  }
  if (fused >= 0) {
    // The surround plane now holds V2 of s_fused (unless it is V1 of s_fused itself).
    std::vector<double> sigmas;
    std::vector<float> bias;
    std::vector<char> own_surround;
    for (int i = 0; i <= fused; ++i) {
      sigmas.push_back(sigma_v1(i));
      bias.push_back(bias_of(i));
      own_surround.push_back(same_sigma(sigma_c(i), sigma_s(i)));
    }
    blurs.fir_rows(sigmas, [&](int y, const float* const* rows) {
      const std::size_t b = std::size_t(y) * width, cols = std::size_t(width);
      const float* surrounds[kMaxGroup];
      for (int top = fused; top >= 0;) {
        const int count = std::min(top + 1, kMaxGroup), base = top - count + 1;
        for (int i = base; i <= top; ++i)
          surrounds[i - base] = own_surround[std::size_t(i)] ? rows[i]
                                : i == fused                 ? surround.data() + b
                                                             : rows[i + 1];
        const ScanScales scan{rows + base, surrounds, bias.data() + base, eps, eps_high,
                              band_width,  base};
        scan_scales_kernel(count, beta > 0, top == scales - 1, base == 0)(scan, v1_m.data() + b,
                                                                          state.data() + b, cols);
        top = base - 1;
      }
      count_row(b, b + cols);
    });
  }
  for (const std::vector<std::size_t>& h : counts)
    for (std::size_t k = 0; k < histogram.size(); ++k) histogram[k] += h[k];
}

}  // namespace

ReinhardLocalAdaptation reinhard_local_adaptation(std::span<const float> lum, int width, int height,
                                                  const ReinhardLocalParams& params) {
  validate(params);
  const std::size_t n = lum.size();
  assert(n == std::size_t(width) * std::size_t(height));
  PlaneVector<float> work(3 * n);  // uninitialised: each plane is written before it is read
  PlaneVector<std::uint16_t> state(n);
  ReinhardLocalAdaptation out;
  out.v1.resize(n);
  out.scale.resize(n);
  adapt(lum, width, height, params, work, out.v1, state);
  for (std::size_t k = 0; k < n; ++k) out.scale[k] = scale_index(state[k]);
  return out;
}

Attributes reinhard_local(const Image& image, const ReinhardLocalParams& params,
                          Image& result_image, ReinhardLocalWorkspace& workspace) {
  require_colour_image(image, "reinhard-local");
  validate(params);
  assert(&result_image != &image);

  // THE SCHEDULE. Fresh memory is slow to fault in (operator.h), so the output image, whose
  // pages are needed anyway, holds the three blur planes (it has 3 or 4 floats per pixel) until
  // the last pass overwrites it with the result; L, V1 and the scan state (16 bits) are the only
  // planes of their own.
  const std::size_t n = image.pixel_count();
  const int width = image.width;
  PlaneVector<float>& lum = workspace.lum;
  lum.resize(n);  // kept when the workspace already has the size: no fresh pages
  // (Lw and its statistics in one pass, luminance_stats from the image storing each block as it
  // goes, measured no faster: 9.8 ms against 3.5 + 6.2; the statistics are bound by their
  // arithmetic, not by reading the plane again.)
  parallel_for_rows(image.height, [&](int y0, int y1) {
    luminance_rows(image, params.weights, y0, y1, lum.data());
  });
  const double l_avg = log_average(std::span<const float>(lum), params.delta);  // eq. 1
  const double scale = l_avg > 0 ? params.key / l_avg : 0.0;  // eq. 2: L = a / L̄w · Lw
  const float sc = float(scale);
  parallel_for_rows(image.height, [&](int y0, int y1) {
    const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
    scale_luminance(lum.data() + b, e - b, sc);
  });

  prepare_output(image, result_image);
  PlaneVector<float>& v1 = workspace.v1;
  PlaneVector<std::uint16_t>& state = workspace.state;
  v1.resize(n);
  state.resize(n);
  std::vector<std::size_t> histogram(std::size_t(params.scales), 0);
  adapt(lum, image.width, image.height, params, std::span<float>(result_image.pixels).first(3 * n),
        v1, state, histogram);

  // Eq. 9 (or the white-point variant) and the colour step, one pass over the output.
  const double inv_white2 = params.white ? 1.0 / (*params.white * *params.white) : 0.0;
  const float w2 = float(inv_white2);
  parallel_for_rows(image.height, [&](int y0, int y1) {
    std::vector<float> ratio(static_cast<std::size_t>(width));
    tone_map_rows(image, lum.data(), v1.data(), sc, w2, y0, y1, ratio.data(), result_image);
  });

  std::string hist;
  for (std::size_t c : histogram) {
    if (!hist.empty()) hist += ',';
    hist += std::to_string(c);
  }

  Attributes out;
  out["reinhard-local:lumWeights"] = format_luminance_weights(params.weights);
  out["reinhard-local:key"] = params.key;
  out["reinhard-local:phi"] = params.phi;
  out["reinhard-local:epsilon"] = params.epsilon;
  out["reinhard-local:epsilonBand"] = params.epsilon_band;
  out["reinhard-local:scales"] = params.scales;
  out["reinhard-local:firstScale"] = params.first_scale;
  out["reinhard-local:scaleRatio"] = params.scale_ratio;
  out["reinhard-local:alpha1"] = params.alpha1;
  out["reinhard-local:alpha2"] = params.alpha2;
  if (params.white) {
    out["reinhard-local:Lwhite"] = *params.white;
  } else {
    out["reinhard-local:Lwhite"] = std::string("off");
  }
  out["reinhard-local:logAverage"] = l_avg;
  out["reinhard-local:delta"] = params.delta;
  out["reinhard-local:exact"] = params.exact ? 1 : 0;
  out["reinhard-local:gaussian"] =
      std::string(to_string(params.exact ? GaussianMethod::direct : params.fast.method));
  out["reinhard-local:directBelowSigma"] = params.fast.direct_below_sigma;
  out["reinhard-local:minCoarseSigma"] = params.fast.min_coarse_sigma;
  out["reinhard-local:scaleHistogram"] = hist;
  return out;
}

ToneMapped reinhard_local(const Image& image, const ReinhardLocalParams& params) {
  ToneMapped result;
  ReinhardLocalWorkspace workspace;
  result.parameters = reinhard_local(image, params, result.image, workspace);
  return result;
}

std::vector<ReinhardLocalSetting> reinhard_local_sweep(const ReinhardLocalParams& base) {
  auto with = [&](const char* name, auto change) {
    ReinhardLocalParams p = base;
    change(p);
    return ReinhardLocalSetting{name, p};
  };
  constexpr double kAll = std::numeric_limits<double>::infinity();
  return {
      with("exact", [](ReinhardLocalParams& p) { p.exact = true; }),
      with("default", [](ReinhardLocalParams&) {}),
      with("coarse>=2", [](ReinhardLocalParams& p) { p.fast.min_coarse_sigma = 2; }),
      with("coarse>=1", [](ReinhardLocalParams& p) { p.fast.min_coarse_sigma = 1; }),
      with("deriche", [](ReinhardLocalParams& p) { p.fast.method = GaussianMethod::deriche; }),
      with("deriche-all",
           [](ReinhardLocalParams& p) {
             p.fast.method = GaussianMethod::deriche;
             p.fast.direct_below_sigma = 0;
           }),
      with("fir<3", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = 3; }),
      with("fir<5", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = 5; }),
      with("fir-all", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = kAll; }),
      with("scales=6", [](ReinhardLocalParams& p) { p.scales = 6; }),
      with("scales=4", [](ReinhardLocalParams& p) { p.scales = 4; }),
  };
}

}  // namespace darkroom
