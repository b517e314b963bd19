// Reinhard et al. 2002, local dodging-and-burning operator. See reinhard_local.h.
#include "tonemap/reinhard_local.h"

#include <fmt/format.h>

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
  // 64 scales is already 1.6^63 ≈ 7e12 px; the cap keeps the chosen index in a byte.
  if (p.scales < 1 || p.scales > 64)
    fail("reinhard-local: scales must be in 1 … 64 (got {})", p.scales);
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

// Bit 7 of a pixel's scale index marks a pixel whose scan has stopped (eq. 8: a scale with
// |V| >= ε was met).
constexpr std::uint8_t kScanStopped = 0x80;

// Eqs. 7–8 at scale `index` for n pixels still scanning: where |V| < ε, V1 and the index move up
// to this scale; elsewhere the scan stops. Branch-free so it vectorises; |V| < ε is tested as
// |V1 − V2| < ε (2^φ a/s² + V1), the same inequality without a division (the bracket is > 0).
// At the first scale (kFirst) every pixel is scanning and V1 is taken whatever V says (s_m >=
// s_1), so v1_m and scale are written without being read: they need no initialising pass.
// Returns how many pixels are still scanning.
template <bool kFirst>
DARKROOM_PIXEL_KERNEL std::size_t scan_scale(const float* __restrict centre,
                                             const float* __restrict surround,
                                             float* __restrict v1_m, std::uint8_t* __restrict scale,
                                             std::size_t n, float bias, float eps,
                                             std::uint8_t index) {
  std::size_t open = 0;
  for (std::size_t k = 0; k < n; ++k) {
    // V1 of a recursive filter may undershoot 0 by rounding next to huge contrasts.
    const float v1 = std::max(centre[k], 0.0f), v2 = std::max(surround[k], 0.0f);
    const std::uint8_t was = kFirst ? std::uint8_t(0) : scale[k];
    const bool scanning = (was & kScanStopped) == 0;
    const bool uniform = std::abs(v1 - v2) < eps * (bias + v1);  // eq. 7, eq. 8
    const bool pass = scanning && uniform;
    v1_m[k] = (kFirst || pass) ? v1 : v1_m[k];
    scale[k] = pass ? index : (scanning ? std::uint8_t(was | kScanStopped) : was);
    open += pass ? 1 : 0;
  }
  return open;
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

// Eqs. 6–8 into caller-provided planes (see reinhard_local_adaptation): `work` holds three planes
// of n floats for the blurs, v1 and scale n values each; everything is written before it is read.
void adapt(std::span<const float> lum, int width, int height, const ReinhardLocalParams& params,
           std::span<float> work, std::span<float> v1_m, std::span<std::uint8_t> scale) {
  const std::size_t n = lum.size();
  assert(n == std::size_t(width) * std::size_t(height) && work.size() >= 3 * n);
  GaussianBlurSettings blur = params.fast;
  if (params.exact) blur.method = GaussianMethod::direct;
  std::span<float> centre = work.subspan(0, n), surround = work.subspan(n, n),
                   scratch = work.subspan(2 * n, n);
  auto blur_into = [&](double sigma, std::span<float> dst) {
    gaussian_blur(lum, dst, width, height, sigma, blur, scratch);
  };

  const float eps = float(params.epsilon);
  const double two_phi_a = std::exp2(params.phi) * params.key;

  blur_into(reinhard_sigma(params.alpha1, params.first_scale), centre);
  double s = params.first_scale;
  for (int i = 0; i < params.scales; ++i, s *= params.scale_ratio) {
    const double sigma_c = reinhard_sigma(params.alpha1, s),
                 sigma_s = reinhard_sigma(params.alpha2, s);
    const bool surround_is_centre = same_sigma(sigma_c, sigma_s);
    if (!surround_is_centre) blur_into(sigma_s, surround);
    const float* c1 = centre.data();
    const float* c2 = surround_is_centre ? centre.data() : surround.data();
    const float bias = float(two_phi_a / (s * s));  // eq. 7's 2^φ a / s²
    const auto index = std::uint8_t(i);
    const std::size_t still_open = parallel_reduce_rows(
        height, std::size_t(0),
        [&](int y0, int y1) {
          const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
          return (i == 0 ? scan_scale<true> : scan_scale<false>)(
              c1 + b, c2 + b, v1_m.data() + b, scale.data() + b, e - b, bias, eps, index);
        },
        [](std::size_t a, std::size_t b) { return a + b; });
    if (still_open == 0 || i + 1 == params.scales) break;
    const double next_c = reinhard_sigma(params.alpha1, s * params.scale_ratio);
    if (!surround_is_centre && same_sigma(next_c, sigma_s)) {
      std::swap(centre, surround);  // V1 at s_(i+1) is V2 at s_i (α2 = ratio · α1)
    } else {
      blur_into(next_c, centre);
    }
  }
  parallel_for_rows(height, [&](int y0, int y1) {
    const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
    for (std::size_t k = b; k < e; ++k) scale[k] &= std::uint8_t(~kScanStopped);
  });
}

}  // namespace

ReinhardLocalAdaptation reinhard_local_adaptation(std::span<const float> lum, int width, int height,
                                                  const ReinhardLocalParams& params) {
  validate(params);
  const std::size_t n = lum.size();
  assert(n == std::size_t(width) * std::size_t(height));
  PlaneVector<float> work(3 * n);  // uninitialised: each plane is written before it is read
  ReinhardLocalAdaptation out;
  out.v1.resize(n);
  out.scale.resize(n);
  adapt(lum, width, height, params, work, out.v1, out.scale);
  return out;
}

ToneMapped reinhard_local(const Image& image, const ReinhardLocalParams& params) {
  require_colour_image(image, "reinhard-local");
  validate(params);

  // THE SCHEDULE. Fresh memory is slow to fault in (operator.h), so the output image, whose
  // pages are needed anyway, holds the three blur planes (it has 3 or 4 floats per pixel) until
  // the last pass overwrites it with the result; L, V1 and the scale index are the only planes
  // of their own.
  const std::size_t n = image.pixel_count();
  const int width = image.width;
  PlaneVector<float> lum(n);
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

  ToneMapped result;
  prepare_output(image, result.image);
  ReinhardLocalAdaptation adaptation;
  adaptation.v1.resize(n);
  adaptation.scale.resize(n);
  adapt(lum, image.width, image.height, params,
        std::span<float>(result.image.pixels).first(3 * n), adaptation.v1, adaptation.scale);

  // Eq. 9 (or the white-point variant) and the colour step, one pass over the output.
  const double inv_white2 = params.white ? 1.0 / (*params.white * *params.white) : 0.0;
  const float w2 = float(inv_white2);
  parallel_for_rows(image.height, [&](int y0, int y1) {
    std::vector<float> ratio(static_cast<std::size_t>(width));
    tone_map_rows(image, lum.data(), adaptation.v1.data(), sc, w2, y0, y1, ratio.data(), result.image);
  });

  using Histogram = std::vector<std::size_t>;
  const Histogram histogram = parallel_reduce_rows(
      image.height, Histogram(std::size_t(params.scales), 0),
      [&](int y0, int y1) {
        Histogram h(std::size_t(params.scales), 0);
        const std::size_t b = std::size_t(y0) * width, e = std::size_t(y1) * width;
        for (std::size_t k = b; k < e; ++k) ++h[adaptation.scale[k]];
        return h;
      },
      [](Histogram a, const Histogram& b) {
        for (std::size_t i = 0; i < a.size(); ++i) a[i] += b[i];
        return a;
      },
      /*grain=*/64);
  std::string hist;
  for (std::size_t c : histogram) {
    if (!hist.empty()) hist += ',';
    hist += std::to_string(c);
  }

  Attributes& out = result.parameters;
  out["reinhard-local:lumWeights"] = format_luminance_weights(params.weights);
  out["reinhard-local:key"] = params.key;
  out["reinhard-local:phi"] = params.phi;
  out["reinhard-local:epsilon"] = params.epsilon;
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
  out["reinhard-local:scaleHistogram"] = hist;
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
      with("deriche-all", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = 0; }),
      with("fir<3", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = 3; }),
      with("fir<5", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = 5; }),
      with("fir-all", [](ReinhardLocalParams& p) { p.fast.direct_below_sigma = kAll; }),
      with("scales=6", [](ReinhardLocalParams& p) { p.scales = 6; }),
      with("scales=4", [](ReinhardLocalParams& p) { p.scales = 4; }),
  };
}

}  // namespace darkroom
