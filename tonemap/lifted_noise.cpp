// Smoothing of lifted noise. See lifted_noise.h.
#include "tonemap/lifted_noise.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

constexpr int kRadius = 2;                              // the 5×5 window
constexpr int kWindow = (2 * kRadius + 1) * (2 * kRadius + 1);
constexpr double kMadToSigma = 1.4826;                  // Gaussian σ from the median |x|
const double kHighPassToNoise = std::sqrt(9.0 / 8.0);  // white noise keeps 8/9 of its variance

// log-linear from 1 at ramp·snr down to 0 at snr.
double ramp_weight(double value, const LiftedNoiseParams& p) {
  if (!(value < p.snr)) return 0.0;
  const double low = p.ramp * p.snr;
  if (value <= low) return 1.0;
  return std::log(p.snr / value) / std::log(p.snr / low);
}

}  // namespace

float lifted_noise_weight(float snr_value, const LiftedNoiseParams& params) {
  return float(ramp_weight(snr_value, params));
}

std::size_t smooth_lifted_noise(Image& picture, std::span<const float> weight,
                                const LiftedNoiseParams& p) {
  if (picture.channels < 3) fail("lifted noise: the picture has {} channels, not RGB", picture.channels);
  if (weight.size() != picture.pixel_count())
    fail("lifted noise: {} weights for {} pixels", weight.size(), picture.pixel_count());
  if (!(p.snr > 0) || !(p.ramp > 0 && p.ramp < 1) || !(p.range_sigmas > 0) ||
      !(p.display_power > 0))
    fail("lifted noise: need snr > 0, 0 < ramp < 1, range_sigmas > 0, display_power > 0");
  const int w = picture.width, h = picture.height, c = picture.channels;
  const std::size_t n = picture.pixel_count();
  std::vector<float> v(n), high(n);
  std::vector<std::uint8_t> changed(n, 0);
  const auto at = [&](const std::vector<float>& plane, int x, int y) {
    return plane[std::size_t(std::clamp(y, 0, h - 1)) * w + std::size_t(std::clamp(x, 0, w - 1))];
  };
  for (int k = 0; k < 3; ++k) {
    parallel_for_rows(h, [&](int y0, int y1) {
      for (std::size_t i = std::size_t(y0) * w; i < std::size_t(y1) * w; ++i)
        v[i] = float(std::pow(std::max(0.0f, picture.pixels[i * c + k]), 1.0 / p.display_power));
    });
    parallel_for_rows(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < w; ++x) {
          double mean = 0;
          for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) mean += at(v, x + i, y + j);
          high[std::size_t(y) * w + x] = float(at(v, x, y) - mean / 9.0);
        }
    });
    parallel_for_rows(h, [&](int y0, int y1) {
      std::array<float, kWindow> spread;
      for (int y = y0; y < y1; ++y)
        for (int x = 0; x < w; ++x) {
          const std::size_t i = std::size_t(y) * w + x;
          if (!(weight[i] > 0)) continue;
          double mean = 0;
          int m = 0;
          for (int j = -kRadius; j <= kRadius; ++j)
            for (int u = -kRadius; u <= kRadius; ++u) {
              spread[std::size_t(m++)] = std::abs(at(high, x + u, y + j));
              mean += at(v, x + u, y + j);
            }
          mean /= kWindow;
          std::nth_element(spread.begin(), spread.begin() + kWindow / 2, spread.end());
          const double sigma = kMadToSigma * spread[kWindow / 2] * kHighPassToNoise;
          if (!(sigma > 0)) continue;  // no noise: nothing to smooth
          // The robust SNR of the linear signal: v's relative noise is 1/display_power of it.
          const double robust = std::min<double>(
              weight[i], ramp_weight(mean / (sigma * p.display_power), p));
          if (!(robust > 0)) continue;
          const double centre = v[i], range = p.range_sigmas * sigma;
          double sum = 0, total = 0;
          for (int j = -kRadius; j <= kRadius; ++j)
            for (int u = -kRadius; u <= kRadius; ++u) {
              const double value = at(v, x + u, y + j), t = (value - centre) / range;
              const double tent = std::max(0.0, 1.0 - t * t);
              sum += tent * value, total += tent;
            }
          const double smoothed = robust * sum / total + (1 - robust) * centre;
          picture.pixels[i * c + k] = float(std::pow(smoothed, p.display_power));
          changed[i] = 1;
        }
    });
  }
  std::size_t count = 0;
  for (std::uint8_t b : changed) count += b;
  return count;
}

}  // namespace darkroom
