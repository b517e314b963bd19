// Durand & Dorsey 2002, bilateral base/detail tone mapping. See durand.h.
#include "tonemap/durand.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/lifted_noise.h"
#include "tonemap/noise_bands.h"
#include "tonemap/fast_math.h"
#include "tonemap/percentiles.h"

namespace darkroom {
namespace {

constexpr float kAbsent = -std::numeric_limits<float>::infinity();
// A base whose range (log10 units) is below this is constant up to float rounding: γ of
// sect. 6 would divide by ~0, so such an image is not compressed (γ = 1, its base maps to 1).
constexpr double kConstantBaseRange = 1e-4;

void validate(const DurandParams& p) {
  const auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!(p.sigma_spatial >= 0 && std::isfinite(p.sigma_spatial)))
    fail("durand: --sigma-spatial must be >= 0 pixels (got {})", p.sigma_spatial);
  if (p.sigma_spatial == 0 && !positive(p.sigma_spatial_fraction))
    fail("durand: --sigma-spatial-fraction must be > 0 (got {})", p.sigma_spatial_fraction);
  if (!positive(p.sigma_range)) fail("durand: --sigma-range must be > 0 (got {})", p.sigma_range);
  if (!(p.contrast >= 1 && std::isfinite(p.contrast)))
    fail("durand: --contrast must be >= 1 (got {})", p.contrast);
  if (p.robust_range &&
      !(p.robust_low_percentile >= 0 && p.robust_low_percentile < p.robust_high_percentile &&
        p.robust_high_percentile <= 100))
    fail("durand: robust percentiles must satisfy 0 <= low < high <= 100 (got {}, {})",
         p.robust_low_percentile, p.robust_high_percentile);
  if (!(p.base_floor_stops >= 0 && std::isfinite(p.base_floor_stops)))
    fail("durand: --base-floor must be >= 0 stops (got {})", p.base_floor_stops);
  if (!(p.floor_percentile >= 0 && p.floor_percentile <= 100))
    fail("durand: --base-floor-percentile must be in [0, 100] (got {})", p.floor_percentile);
  if (!(p.noise_snr >= 0 && std::isfinite(p.noise_snr)))
    fail("durand: --noise-snr must be >= 0 (got {})", p.noise_snr);
  if (p.exact && !positive(p.exact_window))
    fail("durand: exact window must be > 0 sigmas (got {})", p.exact_window);
}

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  static Range merge(Range a, Range b) { return {std::min(a.min, b.min), std::max(a.max, b.max)}; }
};

constexpr float kLog10Of2 = 0.301029996f;
constexpr float kLog2Of10 = 3.32192809f;

// Pseudocode "log(input intensity)" for row y: log10 I, or absent (−Inf) where I <= 0 — a
// black pixel has no logarithm; it takes no part in the filter and comes out black. Two loops:
// the strided gather of I (luminance_block), then the logarithm over a contiguous row
// (vectorised: selects only).
DARKROOM_PIXEL_KERNEL
void log_intensity_row(const Image& image, const LuminanceWeights& weights, int y,
                       float* __restrict out) {
  const int width = image.width, channels = image.channels;
  luminance_block(image.pixels.data() + std::size_t(y) * width * channels, channels,
                  std::size_t(width), weights, out);
  for (int x = 0; x < width; ++x) {
    const float l = out[x];
    const bool here = (l > 0) & (l <= std::numeric_limits<float>::max());  // & : no branch
    const float lg = fast::log2(here ? l : 1.0f) * kLog10Of2;
    out[x] = here ? lg : kAbsent;
  }
}

// Smallest and largest value of a row among those in (0, max float] (kPositive: present
// intensities) or finite (otherwise), merged into lo, hi. Eight running minima and maxima (GCC
// vector extension): GCC does not vectorise a float min/max reduction by itself (it would have
// to assume no NaN), and the scalar loop cost as much as the slice.
template <bool kPositive>
[[gnu::always_inline]] inline void range_row(const float* __restrict v, int n, float& lo_io,
                                             float& hi_io) {
  using Eight = float __attribute__((vector_size(32)));
  constexpr float kMax = std::numeric_limits<float>::max();
  const auto counts = [](auto e) { return (kPositive ? e > 0 : e >= -kMax) & (e <= kMax); };
  Eight lo = lo_io - Eight{}, hi = hi_io - Eight{};
  int x = 0;
  for (; x + 8 <= n; x += 8) {
    Eight e;
    std::memcpy(&e, v + x, sizeof e);
    const auto in = counts(e);  // false for ±Inf and NaN
    lo = (in & (e < lo)) ? e : lo;
    hi = (in & (e > hi)) ? e : hi;
  }
  float l = lo_io, h = hi_io;
  for (int k = 0; k < 8; ++k) l = std::min(l, lo[k]), h = std::max(h, hi[k]);
  for (; x < n; ++x)
    if (counts(v[x])) l = std::min(l, v[x]), h = std::max(h, v[x]);
  lo_io = l, hi_io = h;
}

DARKROOM_PIXEL_KERNEL
void finite_range_row(const float* __restrict v, int n, float& lo, float& hi) {
  range_row<false>(v, n, lo, hi);
}

// The smallest and largest I over the present pixels of rows [y0, y1): {+Inf, 0} if none.
DARKROOM_PIXEL_KERNEL
void intensity_range_rows(const Image& image, const LuminanceWeights& weights, int y0, int y1,
                          float* __restrict row, float& lo, float& hi) {
  lo = std::numeric_limits<float>::infinity(), hi = 0;
  for (int y = y0; y < y1; ++y) {
    luminance_block(image.pixels.data() + std::size_t(y) * image.width * image.channels,
                    image.channels, std::size_t(image.width), weights, row);
    range_row<true>(row, image.width, lo, hi);
  }
}

// The smallest and largest log10 I over the present pixels (no per-pixel logarithm).
Range log_intensity_range(const Image& image, const LuminanceWeights& weights) {
  const Range r = parallel_reduce_rows(
      image.height, Range{},
      [&](int y0, int y1) {
        std::vector<float> row(std::size_t(image.width));
        float lo, hi;
        intensity_range_rows(image, weights, y0, y1, row.data(), lo, hi);
        return hi > 0 ? Range{lo, hi} : Range{};
      },
      Range::merge);
  if (!(r.min <= r.max)) return r;
  return {fast::log2(float(r.min)) * kLog10Of2,
          fast::log2(float(r.max)) * kLog10Of2};  // as the rows compute it
}

Range finite_range(std::span<const float> plane, int width, int height) {
  return parallel_reduce_rows(
      height, Range{},
      [&](int y0, int y1) {
        Range r;
        for (std::size_t i = std::size_t(y0) * width; i < std::size_t(y1) * width; ++i)
          if (std::isfinite(plane[i]))
            r.min = std::min<double>(r.min, plane[i]), r.max = std::max<double>(r.max, plane[i]);
        return r;
      },
      Range::merge);
}

// The luminance percentile the base floor counts from: exact up to 2^20 pixels; above, over every
// k-th pixel (k = ceil(n / 2^20)), a fixed sample whose percentile is within a few hundredths of a
// percentile point of the whole image's, at a fraction of the cost of ranking 16.8 Mpx.
double floor_reference(const Image& image, const LuminanceWeights& weights, double percent) {
  constexpr std::size_t kSample = std::size_t(1) << 20;
  const std::size_t n = image.pixel_count();
  if (n <= kSample) {
    const double p[1] = {percent};
    return percentiles(image, weights, p, PercentileOf::positive)[0];
  }
  const std::size_t stride = (n + kSample - 1) / kSample;
  std::vector<float> sample(n / stride);
  for (std::size_t i = 0; i < sample.size(); ++i)
    sample[i] = luminance_of(image.pixels.data() + i * stride * image.channels, weights);
  return percentile(sample, percent, PercentileOf::positive);
}

// The largest value over the (2r+1)² window around each pixel (borders clamped), separably.
std::vector<float> window_max(const std::vector<float>& v, int width, int height, int r) {
  std::vector<float> rows(v.size()), out(v.size());
  parallel_for_rows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        float m = -std::numeric_limits<float>::infinity();
        for (int i = std::max(0, x - r); i <= std::min(width - 1, x + r); ++i)
          m = std::max(m, v[std::size_t(y) * width + i]);
        rows[std::size_t(y) * width + x] = m;
      }
  });
  parallel_for_rows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        float m = -std::numeric_limits<float>::infinity();
        for (int j = std::max(0, y - r); j <= std::min(height - 1, y + r); ++j)
          m = std::max(m, rows[std::size_t(j) * width + x]);
        out[std::size_t(y) * width + x] = m;
      }
  });
  return out;
}

// The compression of sect. 6 for one row: log O = γ·log F + D − γ·max log F with D = log I − log F,
// and RGB_out = (RGB / I) · 10^(log O) (the pseudocode's colour ratios). Absent pixels are black.
// `k` is a row of scratch. THE SCHEDULE: gather I, the factor over contiguous rows (vectorised),
// then the colour step (operator.h, scale_pixels).
DARKROOM_PIXEL_KERNEL
void compress_row(const Image& in, const LuminanceWeights& weights, int y,
                  const float* __restrict log_i, const float* __restrict log_f, float gamma,
                  float anchor, float floor, float* __restrict k, Image& out) {
  const int width = in.width, channels = in.channels;
  const std::size_t first = std::size_t(y) * width * channels;
  const float* src = in.pixels.data() + first;
  float* dst = out.pixels.data() + first;  // may be src: each sample is read before it is written
  luminance_block(src, channels, std::size_t(width), weights, k);
  for (int x = 0; x < width; ++x) {
    const float intensity = k[x];
    const bool here = log_f[x] > -std::numeric_limits<float>::infinity();  // I > 0 there
    // Below the floor the base keeps its own slope: fb = max(log F, floor) in place of log F.
    const float fb = std::max(log_f[x], floor);
    const float log_o = gamma * fb + (log_i[x] - fb) - gamma * anchor;
    const float o = fast::exp2((here ? log_o : 0.0f) * kLog2Of10);  // absent: log_o is NaN
    // (RGB / I)·o as RGB·(o / I), one division; o / I would overflow for a denormal I: such
    // pixels get the factor for 2^64·I, times 2^64 (exact: powers of two).
    const float s = intensity < std::numeric_limits<float>::min() ? 0x1p64f : 1.0f;
    const float i_safe = here ? intensity * s : 1.0f;
    // The division unconditional and a select only in a factor: GCC (AVX2 clone) will not
    // if-convert a select of a division's result, and the loop would stay scalar.
    k[x] = (o / i_safe) * (here ? s : 0.0f);
  }
  scale_pixels(src, k, dst, width, channels);
}

}  // namespace

double durand_sigma_spatial(const DurandParams& params, int width, int height) {
  return params.sigma_spatial > 0 ? params.sigma_spatial
                                  : params.sigma_spatial_fraction * std::max(width, height);
}

Attributes durand(const Image& image, const DurandParams& params, Image& out) {
  require_colour_image(image, "durand");
  validate(params);
  const int width = image.width, height = image.height;
  const double sigma_s = durand_sigma_spatial(params, width, height);
  const LuminanceWeights& weights = params.weights;

  // THE SCHEDULE. Exact path: log I and log F as planes. Fast path: no full-size plane (faulting
  // in fresh memory costs more than the whole filter here, ≈0.45 s per 64 MB): when `out` is not
  // the input, log I and log F are parked in the first two thirds (or halves, RGBA) of each
  // output row — the pages the output needs anyway — between passes, each as a contiguous run of
  // `width` floats, so parking is a row copy and the slice reads and writes them in place; in
  // place, log I is recomputed from the pixels in each pass and the grid sliced twice, once for
  // the base's range and once for the output. Every row kernel is cloned per CPU target
  // (common/simd.h). Measured on 16.8 Mpx (GoldenGate upscaled, 2 cores, quiet): 64 ms result
  // form, 57 ms into a reused image; 212 ms before the kernels were cloned, the parking made
  // contiguous and the range reductions vectorised.
  std::vector<float> log_i, log_f;
  std::optional<BilateralGrid> grid;
  const bool park = !params.exact && !params.robust_range && &out != &image;
  const std::size_t w = std::size_t(width);
  // Row y's parking place: log I at [0, width), log F at [width, 2 width).
  const auto parked = [&](int y) { return out.pixels.data() + std::size_t(y) * w * image.channels; };
  if (park) prepare_output(image, out);
  if (params.exact && !image.empty()) {  // (an empty image has σs = 0 and nothing to filter)
    log_i.resize(image.pixel_count());
    log_f.resize(image.pixel_count());
    parallel_for_rows(height, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        log_intensity_row(image, weights, y, log_i.data() + std::size_t(y) * width);
    });
    // Base layer log F = bilateral(log I) (sect. 3, eq. 2; σs, σr of sect. 6).
    bilateral_exact(log_i, log_f, width, height, sigma_s, params.sigma_range, params.exact_window);
  } else {
    const Range values = log_intensity_range(image, weights);
    if (values.min <= values.max) {
      grid.emplace(width, height, sigma_s, params.sigma_range, float(values.min), float(values.max),
                   params.grid);
      grid->splat([&](int y, float* row) {
        log_intensity_row(image, weights, y, row);
        if (park) std::copy_n(row, w, parked(y));
      });
      grid->blur();
    }
  }
  // Row y of the fast path: log I in `l` and the sliced base log F into `f`. Parked: in place
  // (`l` and `f` are the parking place; log I is there already when there is a grid).
  const auto base_row = [&](int y, float* l, float* f) {
    if (!(park && grid)) log_intensity_row(image, weights, y, l);
    if (grid)
      grid->slice_row(y, l, f);
    else
      std::fill_n(f, width, kAbsent);  // every pixel is black
  };

  // Base range: min and max of log F (pseudocode), or robust percentiles (these need the plane).
  if (params.robust_range && !params.exact) {
    log_i.resize(image.pixel_count());
    log_f.resize(image.pixel_count());
    parallel_for_rows(height, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        base_row(y, log_i.data() + std::size_t(y) * width, log_f.data() + std::size_t(y) * width);
    });
  }
  const bool planes = !log_f.empty();
  Range r;
  if (params.robust_range) {
    const double p[2] = {params.robust_low_percentile, params.robust_high_percentile};
    const std::vector<double> q = percentiles(log_f, p, PercentileOf::finite);
    r = {q[0], q[1]};
  } else if (planes) {
    r = finite_range(log_f, width, height);
  } else {
    // By groups of four rows, at least two groups a task.
    constexpr int kGroup = 4;
    r = parallel_reduce_rows(
        (height + kGroup - 1) / kGroup, Range{},
        [&](int j0, int j1) {
          std::vector<float> l, f;
          if (!park) l.resize(kGroup * w), f.resize(kGroup * w);
          float lo = std::numeric_limits<float>::infinity(), hi = -lo;
          for (int j = j0; j < j1; ++j) {
            float *lr[kGroup], *fr[kGroup];
            const int rows = std::min(kGroup, height - kGroup * j);
            for (int k = 0; k < rows; ++k) {
              const int y = kGroup * j + k;
              lr[k] = park ? parked(y) : l.data() + k * w;
              fr[k] = park ? parked(y) + w : f.data() + k * w;
              base_row(y, lr[k], fr[k]);
              finite_range_row(fr[k], width, lo, hi);
            }
          }
          return lo <= hi ? Range{lo, hi} : Range{};
        },
        Range::merge, /*grain=*/2);
  }
  const bool any = r.min <= r.max && std::isfinite(r.min);  // false: every pixel is black
  // Ours, against dark noise: the paper maps min to max of the base onto 1/contrast … 1, so a
  // background 20 stops below the lamps, with its sensor noise, is lifted to within 5:1 of them.
  // The floor caps the compressed range at base_floor_stops below a high percentile of the
  // luminance (robust to a sun disk or hot pixels, which would crush a max-relative floor); below
  // it the base keeps slope 1 (compress_row), so noise at the floor stays as dark as the scene
  // has it. Measured per luminance band (noise_bands.h, bench_noise_bands): on the sensor-noise
  // probe the rms 8-bit code noise 16-24 stops below the maximum falls from 68-109 codes to 3-11
  // (reinhard: 2-9; README); images within the range are unchanged bit for bit.
  const double measured_min = r.min;
  double floor_at = -std::numeric_limits<double>::infinity();
  if (any && params.base_floor_stops > 0) {
    const double top = floor_reference(image, weights, params.floor_percentile);
    if (top > 0) floor_at = std::log10(top) - params.base_floor_stops * double(kLog10Of2);
  }
  const bool floored = r.min < floor_at && floor_at < r.max - kConstantBaseRange;
  if (floored) r.min = floor_at;
  const float floor = floored ? float(r.min) : kAbsent;
  const double base_range = any ? r.max - r.min : 0.0;
  // Sect. 6: γ = log10(contrast) / (max log F − min log F); a constant base gets γ = 1.
  // Ours, with the robust range: never above 1, since a range narrower than the target contrast
  // (a dim scene whose brightest 2% is one lamp) would otherwise be expanded, a 1:3 step into a
  // halo; the paper's min-max rule expands such an image to the contrast.
  double gamma = base_range > kConstantBaseRange ? std::log10(params.contrast) / base_range : 1.0;
  if (params.robust_range) gamma = std::min(gamma, 1.0);
  const double anchor = any ? r.max : 0.0;

  // Against lifted noise (lifted_noise.h): the input's local SNR, read before the output is
  // written (it may be the input), turned into each pixel's weight as its base is sliced.
  const bool smooth_noise = params.noise_snr > 0 && any;
  LiftedNoiseParams lifted;
  lifted.snr = params.noise_snr;
  std::vector<float> noise_weight;
  double median_base = 0;
  if (smooth_noise) {
    std::vector<float> level;
    noise_weight = local_snr(image, params.noise_by_level ? &level : nullptr);
    // By level too: smoothed only where the image's own noise at the pixel's level also puts it
    // under the threshold, so that texture and edges over a clean level are not taken for noise.
    if (params.noise_by_level)
      for (std::size_t i = 0; i < noise_weight.size(); ++i)
        noise_weight[i] = std::max(noise_weight[i], level[i]);
    // A pixel is as clean as the cleanest 5×5 window that holds it: a clean pixel beside a noisy
    // region (whose own window takes in the noise) is not smoothed.
    noise_weight = window_max(noise_weight, width, height, 2);
    median_base = std::log10(std::max(floor_reference(image, weights, 50),
                                      double(std::numeric_limits<float>::min())));
  }
  if (!park) prepare_output(image, out);
  parallel_for_rows(height, [&](int y0, int y1) {
    std::vector<float> lf, k(w);
    if (!planes) lf.resize(2 * w);
    for (int y = y0; y < y1; ++y) {
      const float* li = planes ? log_i.data() + std::size_t(y) * width : lf.data();
      const float* fi = planes ? log_f.data() + std::size_t(y) * width : lf.data() + w;
      if (park)  // out of the way first: the output row is written over its parking place
        std::copy_n(parked(y), 2 * w, lf.data());
      else if (!planes)
        base_row(y, lf.data(), lf.data() + w);
      if (smooth_noise)
        for (int x = 0; x < width; ++x) {
          float& weight = noise_weight[std::size_t(y) * w + std::size_t(x)];
          // 1 a stop or more below the median base, 0 at and above it (and where absent).
          const double band = std::clamp((median_base - fi[x]) / double(kLog10Of2), 0.0, 1.0);
          weight = std::isfinite(fi[x]) ? lifted_noise_weight(weight, lifted) * float(band) : 0.0f;
        }
      compress_row(image, weights, y, li, fi, float(gamma), float(anchor), floor, k.data(), out);
    }
  });
  const std::size_t smoothed = smooth_noise ? smooth_lifted_noise(out, noise_weight, lifted) : 0;

  Attributes a;
  a["durand:lumWeights"] = format_luminance_weights(params.weights);
  a["durand:sigmaSpatial"] = sigma_s;
  a["durand:sigmaSpatialFraction"] =
      params.sigma_spatial > 0 ? sigma_s / std::max(width, height) : params.sigma_spatial_fraction;
  a["durand:sigmaRange"] = params.sigma_range;
  a["durand:contrast"] = params.contrast;
  a["durand:path"] = std::string(params.exact ? "exact" : "grid");
  if (params.exact) {
    a["durand:exactWindow"] = params.exact_window;
  } else {
    a["durand:gridSpatialCell"] = params.grid.spatial_cell;
    a["durand:gridRangeCell"] = params.grid.range_cell;
    a["durand:gridCompensate"] = int(params.grid.compensate_interpolation);
  }
  a["durand:baseRange"] = std::string(params.robust_range ? "percentiles" : "min-max");
  if (params.robust_range) {
    a["durand:robustLow"] = params.robust_low_percentile;
    a["durand:robustHigh"] = params.robust_high_percentile;
  }
  a["durand:baseFloorStops"] = params.base_floor_stops;
  a["durand:baseFloorPercentile"] = params.floor_percentile;
  a["durand:noiseSnr"] = params.noise_snr;
  a["durand:noiseByLevel"] = int(params.noise_by_level);
  a["durand:noiseSmoothed"] = int(smoothed);
  a["durand:baseMinMeasured"] = any ? measured_min : 0.0;
  a["durand:baseMin"] = any ? r.min : 0.0;
  a["durand:baseMax"] = anchor;
  a["durand:gamma"] = gamma;
  return a;
}

ToneMapped durand(const Image& image, const DurandParams& params) {
  ToneMapped result;
  result.parameters = durand(image, params, result.image);
  return result;
}

}  // namespace darkroom
