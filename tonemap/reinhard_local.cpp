// Reinhard et al. 2002, local dodging-and-burning operator. See reinhard_local.h.
#include "tonemap/reinhard_local.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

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
    fail("reinhard-local: the blur's min_coarse_sigma must be >= 1 (got {})", p.fast.min_coarse_sigma);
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

// Which step of the downward scan: the top scale (no scale above it), one in between, the bottom
// s_1 (which also applies eq. 8's "s_1 whatever it says"), or s_1 alone (N = 1).
enum class ScanStep { top, middle, bottom, only };

// Eqs. 7–8 at scale i (0-based) for n pixels. Branch-free so it vectorises; |V| is never formed:
// |V| < ε is tested as |V1 − V2| < ε (2^φ a/s² + V1) (the bracket b is > 0), and the band's
//   p = clamp((ε(1+β) − |V|) / (2βε), 0, 1) = clamp((ε(1+β)·b − |V1 − V2|) / (2βε·b), 0, 1).
// kBand false is β = 0: the hard comparison, no division. At the top step y and state are
// written without being read: they need no initialising pass.
template <ScanStep kStep, bool kBand>
DARKROOM_PIXEL_KERNEL void scan_scale(const float* __restrict centre,
                                      const float* __restrict surround, float* __restrict y,
                                      std::uint16_t* __restrict state, std::size_t n, float bias,
                                      float eps, float eps_high, float band_width, int index) {
  const auto stop_here = std::uint16_t(std::max(index - 1, 0) << kPassBits);  // m if s_i fails
  for (std::size_t k = 0; k < n; ++k) {
    // V1 of a recursive filter may undershoot 0 by rounding next to huge contrasts.
    const float v1 = std::max(centre[k], 0.0f), v2 = std::max(surround[k], 0.0f);
    const float b = bias + v1, d = std::abs(v1 - v2);  // eq. 7: V = (V1 − V2) / b
    const bool pass = d < eps * b;                     // eq. 8, the paper's test
    float p;                                           // this scale's pass weight
    if constexpr (kBand) {
      p = std::min(std::max((eps_high * b - d) / (band_width * b), 0.0f), 1.0f);
    } else {
      p = pass ? 1.0f : 0.0f;
    }
    const std::uint16_t was =
        kStep == ScanStep::top || kStep == ScanStep::only ? std::uint16_t(0) : state[k];
    const float above = float(was & kPassMask) * kPassUnit;  // p_(i+1)
    const std::uint16_t m = kStep == ScanStep::top || kStep == ScanStep::only
                                ? std::uint16_t(index << kPassBits)
                                : std::uint16_t(was & ~kPassMask);
    if constexpr (kStep == ScanStep::top || kStep == ScanStep::only) {
      y[k] = v1;  // Y_N = V1_N
    } else if constexpr (kStep == ScanStep::middle) {
      y[k] = (1.0f - above) * v1 + above * y[k];  // Y_i = (1 − p_(i+1)) V1_i + p_(i+1) Y_(i+1)
    } else {
      const float reach = p * above;  // p_1 p_2: s_1 is taken unless the scan goes past s_2
      y[k] = (1.0f - reach) * v1 + reach * y[k];
    }
    const auto q = std::uint16_t(std::int32_t(p * kPassOne + 0.5f));  // p for the scale below
    state[k] = std::uint16_t((pass ? m : stop_here) | q);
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
    scale_pixels(in.pixels.data() + row * channels, ratio, out.pixels.data() + row * channels, width, channels);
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

// Adds the pixels of each scale index m in state[0, n) to h[m]. Four sets of counters, so that
// runs of one m (the common case) do not wait on the store of their own previous increment:
// with one, the histogram cost 3.4 ms a pass on 16.8 Mpx.
void count_scales(const std::uint16_t* __restrict state, std::size_t n, std::size_t* __restrict h) {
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

using ScanKernel = void (*)(const float*, const float*, float*, std::uint16_t*, std::size_t, float,
                            float, float, float, int);
template <bool kBand>
ScanKernel scan_kernel(ScanStep step) {
  switch (step) {
    case ScanStep::top:
      return scan_scale<ScanStep::top, kBand>;
    case ScanStep::middle:
      return scan_scale<ScanStep::middle, kBand>;
    case ScanStep::bottom:
      return scan_scale<ScanStep::bottom, kBand>;
    case ScanStep::only:
      break;
  }
  return scan_scale<ScanStep::only, kBand>;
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
  auto kernel_of = [&](int i) {
    const ScanStep step = scales == 1       ? ScanStep::only
                          : i == scales - 1 ? ScanStep::top
                          : i == 0          ? ScanStep::bottom
                                            : ScanStep::middle;
    return beta > 0 ? scan_kernel<true>(step) : scan_kernel<false>(step);
  };
  // Pixels per scale index, from the state as the bottom scan leaves it (rows still in cache);
  // integer counts, so the per-thread sums add up the same in any order.
  tbb::enumerable_thread_specific<std::vector<std::size_t>> counts(histogram.size(), 0);
  auto count_row = [&](std::size_t b, std::size_t e) {
    if (histogram.empty()) return;
    std::vector<std::size_t>& h = counts.local();
    count_scales(state.data() + b, e - b, h.data());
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
  for (int i = scales - 1; i >= 0; --i) {  // downwards: see the derivation above scan_scale
    const bool surround_is_centre = same_sigma(sigma_c(i), sigma_s(i));
    if (i == scales - 1 && !surround_is_centre) blur_into(sigma_s(i), surround);
    if (i == fused) break;  // scales fused … 0 below, in one pass
    const float* c1 = centre.data();
    const float* c2 = surround_is_centre ? centre.data() : surround.data();
    const float bias = bias_of(i);
    const ScanKernel kernel = kernel_of(i);
    parallel_for_rows(height, [&](int y0, int y1) {
      const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
      kernel(c1 + b, c2 + b, v1_m.data() + b, state.data() + b, e - b, bias, eps, eps_high,
             band_width, i);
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
    std::vector<ScanKernel> kernels;
    std::vector<char> own_surround;
    for (int i = 0; i <= fused; ++i) {
      sigmas.push_back(sigma_v1(i));
      bias.push_back(bias_of(i));
      kernels.push_back(kernel_of(i));
      own_surround.push_back(same_sigma(sigma_c(i), sigma_s(i)));
    }
    blurs.fir_rows(sigmas, [&](int y, const float* const* rows) {
      const std::size_t b = std::size_t(y) * width, cols = std::size_t(width);
      for (int i = fused; i >= 0; --i) {
        const float* c1 = rows[i];
        const float* c2 = own_surround[std::size_t(i)] ? c1
                          : i == fused                 ? surround.data() + b
                                                       : rows[i + 1];
        kernels[std::size_t(i)](c1, c2, v1_m.data() + b, state.data() + b, cols,
                                bias[std::size_t(i)], eps, eps_high, band_width, i);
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

Attributes reinhard_local(const Image& image, const ReinhardLocalParams& params, Image& result_image,
                          ReinhardLocalWorkspace& workspace) {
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
  const LuminanceStats stats = luminance_stats(std::span<const float>(lum), params.delta);
  const double l_avg = stats.log_average;                     // eq. 1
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
      with("deriche-all", [](ReinhardLocalParams& p) {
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
