// TMQI, Yeganeh & Wang 2013. See tmqi.h for the conventions.
#include "tonemap/tmqi.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/parallel.h"
#include "tonemap/display_encoding.h"

namespace darkroom {

namespace {

constexpr int kRadius = 5, kTaps = 2 * kRadius + 1;  // the 11 × 11 window, sect. II-A
constexpr double kWindowSigma = 1.5;
// Sect. II-A: the weights of the five scales, finest first, and the SSIM-like constants.
constexpr std::array<double, kTmqiScales> kScaleWeights{0.0448, 0.2856, 0.3001, 0.2363, 0.1333};
constexpr double kC1 = 0.01, kC2 = 10.0;
// Sect. II-B: brightness ~ Gaussian (mean 115.94, sd 27.99), contrast / 64.29 ~ Beta(4.4, 10.1).
constexpr double kBrightnessMean = 115.94, kBrightnessSd = 27.99;
constexpr double kContrastAlpha = 4.4, kContrastBeta = 10.1, kContrastScale = 64.29;
constexpr int kBlock = 11;
// Sect. II-C: Q = a S^alpha + (1 - a) N^beta.
constexpr double kA = 0.8012, kAlpha = 0.3046, kBeta = 0.7088;
// A variance below this fraction of E[x²] is the rounding noise of E[x²] − E[x]²: taken as 0.
constexpr double kVarianceNoise = 64 * std::numeric_limits<double>::epsilon();

using Plane = std::vector<double>;

std::array<double, kTaps> window_weights() {
  std::array<double, kTaps> g{};
  double sum = 0;
  for (int k = 0; k < kTaps; ++k) sum += g[k] = std::exp(-double((k - kRadius) * (k - kRadius)) / (2 * kWindowSigma * kWindowSigma));
  for (double& v : g) v /= sum;  // the 2-D window g(i)·g(j) then sums to 1
  return g;
}

// Mannos & Sakrison's contrast sensitivity, A(f) = 2.6 (0.0192 + 0.114 f) exp(−(0.114 f)^1.1),
// f in cycles/degree (sect. II-A).
double mannos_csf(double f) { return 2.6 * (0.0192 + 0.114 * f) * std::exp(-std::pow(0.114 * f, 1.1)); }

// Sect. II-A: the standard deviation at which a scale's signal becomes visible, from the CSF at a
// mean intensity of 128 (the reference's constants: 128 / (1.4 · 100 · A(f))).
double visibility_threshold(double cycles_per_degree) { return 128.0 / (1.4 * 100.0 * mannos_csf(cycles_per_degree)); }

// Sect. II-A: σ mapped through the Gaussian cumulative of mean τ and spread τ/3.
double visible_sigma(double sigma, double tau) {
  return 0.5 * std::erfc(-(sigma - tau) / (tau / 3.0 * std::sqrt(2.0)));
}

double sigma_from(double second_moment, double mean) {
  const double variance = second_moment - mean * mean;
  return variance > kVarianceNoise * second_moment ? std::sqrt(variance) : 0.0;
}

double mean_of(const Plane& p) {
  double sum = 0;
  for (double v : p) sum += v;
  return sum / double(p.size());
}

// The 2 × 2 block means of a plane: ceil(w/2) × ceil(h/2), an odd last row or column averaged
// with itself.
Plane half_scale(const Plane& in, int w, int h) {
  const int w2 = (w + 1) / 2, h2 = (h + 1) / 2;
  Plane out(std::size_t(w2) * h2);
  parallel_for_rows(h2, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      const double* r0 = &in[std::size_t(2 * y) * w];
      const double* r1 = &in[std::size_t(std::min(2 * y + 1, h - 1)) * w];
      for (int x = 0; x < w2; ++x) {
        const int a = 2 * x, b = std::min(2 * x + 1, w - 1);
        out[std::size_t(y) * w2 + x] = 0.25 * (r0[a] + r0[b] + r1[a] + r1[b]);
      }
    }
  });
  return out;
}

// The sum of the local structural fidelity over output rows [r0, r1) of one scale (sect. II-A),
// windows wholly inside the image. x and y enter less their planes' means x0 and y0, which
// changes no (co)variance but shrinks the cancellation in E[x²] − E[x]² (a flat picture's
// covariance with the scene comes out 0 instead of a 1e-5 of rounding). THE SCHEDULE: horizontal
// window sums of x, y, x², y², xy for the rows the windows cover, then the vertical sums one
// output row at a time.
double fidelity_sum(const double* x, const double* y, double x0, double y0, int w, int r0, int r1,
                    double tau, const std::array<double, kTaps>& g) {
  const int ow = w - 2 * kRadius, rows = r1 - r0 + 2 * kRadius;
  std::vector<double> h(std::size_t(5) * rows * ow, 0.0);
  auto plane = [&](int q, int row) { return &h[(std::size_t(q) * rows + row) * ow]; };
  for (int row = 0; row < rows; ++row) {
    const double* xr = x + std::size_t(r0 + row) * w;
    const double* yr = y + std::size_t(r0 + row) * w;
    double *hx = plane(0, row), *hy = plane(1, row), *hxx = plane(2, row), *hyy = plane(3, row), *hxy = plane(4, row);
    for (int k = 0; k < kTaps; ++k) {
      const double gk = g[k];
      for (int c = 0; c < ow; ++c) {
        const double a = xr[c + k] - x0, b = yr[c + k] - y0;
        hx[c] += gk * a;
        hy[c] += gk * b;
        hxx[c] += gk * (a * a);
        hyy[c] += gk * (b * b);
        hxy[c] += gk * (a * b);
      }
    }
  }
  std::vector<double> v(std::size_t(5) * ow);
  double sum = 0;
  for (int r = 0; r < r1 - r0; ++r) {
    std::fill(v.begin(), v.end(), 0.0);
    for (int k = 0; k < kTaps; ++k)
      for (int q = 0; q < 5; ++q) {
        const double* src = plane(q, r + k);
        double* dst = &v[std::size_t(q) * ow];
        for (int c = 0; c < ow; ++c) dst[c] += g[k] * src[c];
      }
    for (int c = 0; c < ow; ++c) {
      const double mx = v[c], my = v[ow + c];
      const double sx = sigma_from(v[2 * ow + c], mx), sy = sigma_from(v[3 * ow + c], my);
      const double sxy = v[4 * ow + c] - mx * my;
      const double px = visible_sigma(sx, tau), py = visible_sigma(sy, tau);
      sum += (2 * px * py + kC1) / (px * px + py * py + kC1) * ((sxy + kC2) / (sx * sy + kC2));
    }
  }
  return sum;
}

// Mean local structural fidelity of one scale.
double scale_fidelity(const Plane& x, const Plane& y, int w, int h, double cycles_per_degree) {
  const std::array<double, kTaps> g = window_weights();
  const double tau = visibility_threshold(cycles_per_degree);
  const int out_rows = h - 2 * kRadius;
  const double x0 = mean_of(x), y0 = mean_of(y);
  const double sum = parallel_reduce_rows(
      out_rows, 0.0, [&](int r0, int r1) { return fidelity_sum(x.data(), y.data(), x0, y0, w, r0, r1, tau, g); },
      [](double a, double b) { return a + b; }, /*grain=*/32);
  return sum / (double(out_rows) * double(w - 2 * kRadius));
}

// Sect. II-B, the contrast term: mean of the 11 × 11 blocks' standard deviations (N − 1), each
// block weighing by the pixels it covers, partial blocks padded with zeros (see tmqi.h).
double mean_block_contrast(const Plane& y, int w, int h) {
  const int bw = (w + kBlock - 1) / kBlock, bh = (h + kBlock - 1) / kBlock;
  const double sum = parallel_reduce_rows(
      bh, 0.0,
      [&](int b0, int b1) {
        double acc = 0;
        for (int by = b0; by < b1; ++by)
          for (int bx = 0; bx < bw; ++bx) {
            const int x0 = bx * kBlock, y0 = by * kBlock;
            const int x1 = std::min(x0 + kBlock, w), y1 = std::min(y0 + kBlock, h);
            const int covered = (x1 - x0) * (y1 - y0);
            double total = 0;
            for (int yy = y0; yy < y1; ++yy)
              for (int xx = x0; xx < x1; ++xx) total += y[std::size_t(yy) * w + xx];
            const double mean = total / (kBlock * kBlock);
            double squares = double(kBlock * kBlock - covered) * mean * mean;  // the zero padding
            for (int yy = y0; yy < y1; ++yy)
              for (int xx = x0; xx < x1; ++xx) {
                const double d = y[std::size_t(yy) * w + xx] - mean;
                squares += d * d;
              }
            acc += covered * std::sqrt(squares / (kBlock * kBlock - 1));
          }
        return acc;
      },
      [](double a, double b) { return a + b; }, /*grain=*/1);
  return sum / (double(w) * double(h));
}

// Sect. II-B: N = P_brightness · P_contrast, each density divided by its largest value.
double naturalness(double mean, double contrast) {
  const double brightness = std::exp(-(mean - kBrightnessMean) * (mean - kBrightnessMean) /
                                     (2 * kBrightnessSd * kBrightnessSd));
  const double t = contrast / kContrastScale;
  if (!(t > 0 && t < 1)) return 0.0;  // the Beta density vanishes outside (0, 1)
  const double mode = (kContrastAlpha - 1) / (kContrastAlpha + kContrastBeta - 2);
  const double beta = std::pow(t / mode, kContrastAlpha - 1) * std::pow((1 - t) / (1 - mode), kContrastBeta - 1);
  return brightness * beta;
}

std::array<int, 2> level_size(int w, int h, int level) {
  for (int l = 0; l < level; ++l) w = (w + 1) / 2, h = (h + 1) / 2;
  return {w, h};
}

void require_size(int w, int h, const char* what) {
  if (w < kTmqiMinSide || h < kTmqiMinSide)
    fail("TMQI: the {} is {}x{}; its five scales need at least {}x{} pixels", what, w, h, kTmqiMinSide,
         kTmqiMinSide);
}

}  // namespace

TmqiReference tmqi_reference(const Image& hdr) {
  if (hdr.channels < 3) fail("TMQI: the HDR image needs R, G and B");
  require_size(hdr.width, hdr.height, "HDR image");
  TmqiReference ref;
  ref.width = hdr.width, ref.height = hdr.height;
  const std::size_t n = hdr.pixel_count();
  Plane lum(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &hdr.pixels[i * hdr.channels];
    lum[i] = 0.2126 * double(p[0]) + 0.7152 * double(p[1]) + 0.0722 * double(p[2]);
    if (!std::isfinite(lum[i])) fail("TMQI: the HDR image holds a non-finite value at pixel {}", i);
  }
  const auto [lo, hi] = std::minmax_element(lum.begin(), lum.end());
  const double l_min = *lo, range = *hi - *lo;
  constexpr double kTop = 4294967295.0;  // 2^32 − 1
  double factor = 0;
  if (range > 0) {
    factor = kTop / range;
    if (factor >= 1) factor = std::round(factor);  // the reference rounds the factor
  }
  for (double& v : lum) v = (v - l_min) * factor;

  ref.levels[0] = std::move(lum);
  for (int l = 0; l < kTmqiScales; ++l) {
    const auto [w, h] = level_size(hdr.width, hdr.height, l);
    ref.widths[l] = w, ref.heights[l] = h;
    if (l > 0) ref.levels[l] = half_scale(ref.levels[l - 1], ref.widths[l - 1], ref.heights[l - 1]);
  }
  return ref;
}

TmqiScore tmqi(const TmqiReference& hdr, const Image& ldr) {
  if (ldr.channels < 3) fail("TMQI: the picture needs R, G and B");
  if (ldr.width != hdr.width || ldr.height != hdr.height)
    fail("TMQI: the picture is {}x{} but the HDR image is {}x{}", ldr.width, ldr.height, hdr.width, hdr.height);
  const std::size_t n = ldr.pixel_count();
  Plane y(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &ldr.pixels[i * ldr.channels];
    y[i] = 0.2126 * quantize_8bit(p[0]) + 0.7152 * quantize_8bit(p[1]) + 0.0722 * quantize_8bit(p[2]);
  }

  TmqiScore score;
  score.mean = mean_of(y);
  score.contrast = mean_block_contrast(y, ldr.width, ldr.height);
  score.n = naturalness(score.mean, score.contrast);

  score.s = 1;
  double cycles_per_degree = 16;  // the finest scale; halved with each coarser one
  for (int l = 0; l < kTmqiScales; ++l, cycles_per_degree /= 2) {
    if (l > 0) y = half_scale(y, hdr.widths[l - 1], hdr.heights[l - 1]);
    score.scales[l] = scale_fidelity(hdr.levels[l], y, hdr.widths[l], hdr.heights[l], cycles_per_degree);
    score.s *= score.scales[l] > 0 ? std::pow(score.scales[l], kScaleWeights[l]) : 0.0;
  }
  score.q = kA * std::pow(score.s, kAlpha) + (1 - kA) * std::pow(score.n, kBeta);
  return score;
}

TmqiScore tmqi(const Image& hdr, const Image& ldr) { return tmqi(tmqi_reference(hdr), ldr); }

}  // namespace darkroom
