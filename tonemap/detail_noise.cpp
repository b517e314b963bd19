// The finest detail's noise per base band, and the noise floor. See detail_noise.h.
#include "tonemap/detail_noise.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tonemap/fast_math.h"

namespace darkroom {

namespace {

constexpr int kMaxBands = 1024;  // 512 stops: more than any float image spans
constexpr float kLog10Of2 = 0.301029996f;

}  // namespace

DetailNoise::DetailNoise(double log_min, double log_max)
    : log_min_(log_min),
      bands_(std::isfinite(log_min) && log_max >= log_min
                 ? std::min(kMaxBands, int((log_max - log_min) / kBandLog10) + 1)
                 : 0),
      counts_(std::size_t(bands_) * 6 * kBins, 0u) {}

void DetailNoise::add_rows(const float* const* rgb, int channels, const float* const* base,
                           int width) {
  if (bands_ == 0) return;
  std::vector<std::uint32_t>& c = counts_.local();
  auto bin_of = [](float h) {
    return h > 0
               ? std::clamp(
                     int((fast::log2(h) * kLog10Of2 - float(kLowestLog10)) * float(kBinsPerDecade)),
                     0, kBins - 1)
               : 0;
  };
  for (int x = 0; x + 3 < width; x += 4) {
    double mean_base = 0;
    for (int j = 0; j < kRows; ++j)
      for (int i = 0; i < 4; ++i) mean_base += base[j][x + i];
    mean_base /= 16;
    if (!std::isfinite(mean_base)) continue;
    const int band = std::clamp(int((mean_base - log_min_) / kBandLog10), 0, bands_ - 1);
    for (int k = 0; k < 3; ++k) {
      float v[4][4];
      bool present = true;
      for (int j = 0; j < kRows; ++j)
        for (int i = 0; i < 4; ++i) {
          const float s = rgb[j][(x + i) * channels + k];
          present = present && s > 0 && s <= std::numeric_limits<float>::max();
          v[j][i] = present ? fast::log2(s) * kLog10Of2 : 0.0f;
        }
      if (!present) continue;
      std::uint32_t* h1 = c.data() + ((std::size_t(band) * 3 + std::size_t(k)) * 2) * kBins;
      std::uint32_t* h2 = h1 + kBins;
      float mean[2][2];
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
          const float a = v[2 * j][2 * i], b = v[2 * j][2 * i + 1];
          const float d = v[2 * j + 1][2 * i], e = v[2 * j + 1][2 * i + 1];
          ++h1[bin_of(std::abs(0.5f * (a - b - d + e)))];
          mean[j][i] = 0.25f * (a + b + d + e);
        }
      ++h2[bin_of(std::abs(0.5f * (mean[0][0] - mean[0][1] - mean[1][0] + mean[1][1])))];
    }
  }
}

std::vector<DetailNoise::Band> DetailNoise::bands() const {
  std::vector<std::uint64_t> total(std::size_t(bands_) * 6 * kBins, 0);
  for (const std::vector<std::uint32_t>& c : counts_)
    for (std::size_t i = 0; i < total.size(); ++i) total[i] += c[i];
  // Robust spread of one histogram: 1.4826 · its median (the middle of the median's bin).
  auto spread = [](const std::uint64_t* h, std::uint64_t n) {
    std::uint64_t below = 0;
    int median = 0;
    while (below + h[median] < (n + 1) / 2) below += h[median++];
    return 1.4826 * std::pow(10.0, kLowestLog10 + (median + 0.5) / kBinsPerDecade);
  };
  std::vector<Band> out(static_cast<std::size_t>(bands_));
  for (int k = 0; k < bands_; ++k) {
    Band& band = out[std::size_t(k)];
    band.low = log_min_ + k * kBandLog10;
    for (int channel = 0; channel < 3; ++channel) {
      const std::uint64_t* h1 =
          total.data() + ((std::size_t(k) * 3 + std::size_t(channel)) * 2) * kBins;
      const std::uint64_t* h2 = h1 + kBins;
      std::uint64_t fine = 0;
      for (int i = 0; i < kBins; ++i) fine += h1[i];
      const std::uint64_t blocks = fine / 4;  // four sub-blocks per block
      band.blocks = std::max(band.blocks, blocks);
      if (blocks < std::uint64_t(kMinBlocks)) continue;
      const double s1 = spread(h1, fine), s2 = spread(h2, blocks);
      band.noise = std::max(band.noise, std::sqrt(std::max(0.0, 4.0 / 3.0 * (s1 * s1 - s2 * s2))));
    }
  }
  return out;
}

double DetailNoise::floor(double snr) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (!(snr > 0)) return kNone;
  const std::vector<Band> all = bands();
  const double noisy = 1.0 / (snr * std::log(10.0));
  std::uint64_t blocks = 0;
  for (const Band& b : all) blocks += b.blocks;
  double floor = kNone, median = kNone;
  std::uint64_t below = 0;
  bool run = true;
  for (const Band& b : all) {
    below += b.blocks;
    if (median == kNone && 2 * below >= blocks) median = b.low + kBandLog10;
    if (b.blocks < std::uint64_t(kMinBlocks) || !run) continue;
    if (b.noise > noisy) {
      floor = b.low + kBandLog10;
    } else {
      run = false;
    }
  }
  return std::min(floor, median);
}

}  // namespace darkroom
