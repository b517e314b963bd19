// Noise amplification per luminance band. See noise_bands.h.
#include "tonemap/noise_bands.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/display_encoding.h"
#include "tonemap/luminance.h"

namespace darkroom {

namespace {

// IEC 61966-2-1 in double, as 0–255 without quantisation: the measure must see changes smaller
// than one code.
double srgb_code(double linear) {
  const double x = std::clamp(linear, 0.0, 1.0);
  return 255.0 * (x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055);
}

double largest_luminance(const Image& image) {
  double largest = 0;
  for (std::size_t i = 0; i < image.pixel_count(); ++i) {
    const double l = luminance_of(image.pixels.data() + i * image.channels, kReinhardWeights);
    if (std::isfinite(l)) largest = std::max(largest, l);
  }
  return largest;
}

struct BandSums {
  std::size_t pixels = 0, logged = 0;
  double level = 0, code_sq = 0, input_sq = 0, log_in_sq = 0, log_out_sq = 0;
};

}  // namespace

std::vector<BandNoise> noise_by_band(const Image& clean_in, const Image& noisy_in,
                                     const Image& clean_out, const Image& noisy_out,
                                     double band_stops, int bands) {
  for (const Image* image : {&noisy_in, &clean_out, &noisy_out})
    if (image->width != clean_in.width || image->height != clean_in.height)
      fail("noise bands: the clean and noisy images and their outputs must have one size");
  if (!(band_stops > 0) || bands < 1) fail("noise bands: need band_stops > 0 and bands >= 1");
  const double top = largest_luminance(clean_in);
  std::vector<BandSums> sums(static_cast<std::size_t>(bands));
  for (std::size_t i = 0; i < clean_in.pixel_count(); ++i) {
    const float* ci = clean_in.pixels.data() + i * clean_in.channels;
    const float* ni = noisy_in.pixels.data() + i * noisy_in.channels;
    const double l = luminance_of(ci, kReinhardWeights);
    if (!(l > 0) || !(top > 0)) continue;
    const int band = int(std::floor(std::log2(top / l) / band_stops));
    if (band < 0 || band >= bands) continue;
    BandSums& s = sums[std::size_t(band)];
    const float* co = clean_out.pixels.data() + i * clean_out.channels;
    const float* no = noisy_out.pixels.data() + i * noisy_out.channels;
    const double l_noisy = luminance_of(ni, kReinhardWeights);
    double level = 0, code_sq = 0;
    for (int c = 0; c < 3; ++c) {
      const double a = srgb_code(co[c]), b = srgb_code(no[c]);
      level += a / 3;
      code_sq += (b - a) * (b - a) / 3;
    }
    ++s.pixels;
    s.level += level;
    s.code_sq += code_sq;
    s.input_sq += (l_noisy - l) * (l_noisy - l) / (l * l);
    const double y = luminance_of(co, kReinhardWeights), y_noisy = luminance_of(no, kReinhardWeights);
    if (l_noisy > 0 && y > 0 && y_noisy > 0) {
      const double d_in = std::log(l_noisy / l), d_out = std::log(y_noisy / y);
      s.log_in_sq += d_in * d_in;
      s.log_out_sq += d_out * d_out;
      ++s.logged;
    }
  }
  std::vector<BandNoise> out(static_cast<std::size_t>(bands));
  for (int b = 0; b < bands; ++b) {
    const BandSums& s = sums[std::size_t(b)];
    BandNoise& n = out[std::size_t(b)];
    n.top_stops = b * band_stops;
    n.pixels = s.pixels;
    if (s.pixels == 0) continue;
    const double count = double(s.pixels);
    n.level = s.level / count;
    n.code_noise = std::sqrt(s.code_sq / count);
    n.input_noise = std::sqrt(s.input_sq / count);
    n.gain = s.log_in_sq > 0 ? std::sqrt(s.log_out_sq / s.log_in_sq) : 0.0;
  }
  return out;
}

Image add_sensor_noise(const Image& clean, double floor_stops, double shot, std::uint32_t seed) {
  if (clean.channels < 3) fail("sensor noise: the image must have R, G, B");
  const double top = largest_luminance(clean);
  const double read = top * std::exp2(-floor_stops);
  Image noisy = clean;
  // One stream in raster order: the noise is a function of (seed, sample) only.
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (std::size_t i = 0; i < noisy.pixel_count(); ++i) {
    float* p = noisy.pixels.data() + i * noisy.channels;
    for (int c = 0; c < 3; ++c) {
      const double l = std::max(0.0, double(p[c]));
      const double sigma = std::sqrt(shot * shot * top * l + read * read);
      p[c] = float(std::max(0.0, l + sigma * normal(rng)));
    }
  }
  return noisy;
}

Image noise_band_probe(int width, int height, double stops) {
  if (width < 2 || height < 1) fail("noise band probe: size must be at least 2x1");
  Image image = Image::rgb(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double t = double(x) / (width - 1), v = height > 1 ? double(y) / (height - 1) : 0.0;
      const double level = std::exp2(-stops * t + 0.25 * std::sin(3.14159265358979 * v));
      const double hue = 6.2831853 * (v + 0.5 * t);
      float* p = image.pixel(x, y);
      p[0] = float(level * (0.75 + 0.25 * std::cos(hue)));
      p[1] = float(level * (0.75 + 0.25 * std::cos(hue - 2.1)));
      p[2] = float(level * (0.75 + 0.25 * std::cos(hue + 2.1)));
    }
  return image;
}

DarkBandNoise dark_band_noise(const Image& input, const Image& encoded, double fraction,
                              const std::vector<float>* snr) {
  if (encoded.width != input.width || encoded.height != input.height || encoded.channels < 3 ||
      input.channels < 3)
    fail("dark band noise: the picture is {}x{} with {} channels, its input {}x{} with {}",
         encoded.width, encoded.height, encoded.channels, input.width, input.height,
         input.channels);
  if (!(fraction > 0 && fraction <= 1)) fail("dark band noise: fraction must be in (0, 1]");
  if (snr && snr->size() != input.pixel_count())
    fail("dark band noise: {} SNR values for {} pixels", snr->size(), input.pixel_count());
  const std::vector<float> lum = luminance(input, kReinhardWeights);
  std::vector<std::size_t> order(lum.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  const std::size_t n =
      std::min(order.size(), std::size_t(std::ceil(fraction * double(lum.size()))));
  DarkBandNoise d;
  if (n == 0) return d;
  std::nth_element(
      order.begin(), order.begin() + std::ptrdiff_t(n - 1), order.end(),
      [&](std::size_t a, std::size_t b) { return lum[a] < lum[b] || (lum[a] == lum[b] && a < b); });
  std::vector<bool> dark(lum.size(), false);
  for (std::size_t i = 0; i < n; ++i) dark[order[i]] = true;
  const int w = encoded.width, h = encoded.height, c = encoded.channels;
  auto code = [&](int x, int y, int k) {
    return double(quantize_8bit(encoded.pixels[(std::size_t(y) * w + x) * c + k]));
  };
  double level = 0, power = 0;
  std::size_t clean = 0;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      if (!dark[std::size_t(y) * w + x]) continue;
      ++d.pixels;
      if (snr && (*snr)[std::size_t(y) * w + x] >= 10) ++clean;
      for (int k = 0; k < 3; ++k) {
        double mean = 0;
        for (int j = -1; j <= 1; ++j)
          for (int i = -1; i <= 1; ++i) mean += code(x + i, y + j, k);
        const double v = code(x, y, k), high = v - mean / 9.0;
        level += v;
        power += high * high;
      }
    }
  if (d.pixels) {
    d.level = level / (3.0 * double(d.pixels));
    d.noise = std::sqrt(power / (3.0 * double(d.pixels)));
    d.snr10_fraction = double(clean) / double(d.pixels);
  }
  return d;
}

std::vector<float> render_snr(const Image& reference, int spp) {
  if (spp < 1) fail("render SNR: spp must be >= 1 (got {})", spp);
  int mean[3], moment[3];
  const char* names[3] = {"R", "G", "B"};
  for (int k = 0; k < 3; ++k) {
    const auto at = [&](const std::string& name) {
      const auto it = std::find(reference.channel_names.begin(), reference.channel_names.end(), name);
      if (it == reference.channel_names.end())
        fail("render SNR: the reference has no channel {} (a render's output has R, G, B and "
             "moment2.R/G/B)", name);
      return int(it - reference.channel_names.begin());
    };
    mean[k] = at(names[k]);
    moment[k] = at(std::string("moment2.") + names[k]);
  }
  std::vector<float> snr(reference.pixel_count());
  for (std::size_t i = 0; i < snr.size(); ++i) {
    const float* p = reference.pixels.data() + i * std::size_t(reference.channels);
    double lowest = INFINITY;
    for (int k = 0; k < 3; ++k) {
      const double m = p[mean[k]], variance = std::max(0.0, double(p[moment[k]]) - m * m);
      const double sigma = std::sqrt(variance / spp);
      lowest = std::min(lowest, sigma > 0 ? m / sigma : (m > 0 ? INFINITY : 0.0));
    }
    snr[i] = float(lowest);
  }
  return snr;
}

namespace {

// The level model's bins: half-stop bins of the signal relative to the image's largest (so that
// a scaled image bins alike) over 2^-128 … 1, and eighth-stop bins of the relative noise
// (noise / signal) over 2^-24 … 2^8.
constexpr int kLevelBins = 256, kNoiseBins = 256;
constexpr double kLevelLow = -128, kLevelStep = 0.5, kNoiseLow = -24, kNoiseStep = 0.125;
constexpr std::size_t kLevelMinPixels = 64;  // fewer pixels at a level: no model there
constexpr double kLevelQuantile = 0.5;

int level_bin(double signal) {
  return std::clamp(int(std::floor((std::log2(signal) - kLevelLow) / kLevelStep)), 0, kLevelBins - 1);
}
int noise_bin(double relative) {
  return std::clamp(int(std::floor((std::log2(relative) - kNoiseLow) / kNoiseStep)), 0, kNoiseBins - 1);
}

}  // namespace

namespace {

// Reads at clamped coordinates as plain offsets: a plane of w × h padded by kPad copies of its
// edge pixels on every side.
constexpr int kPad = 2;

template <typename T>
void pad_edges(std::vector<T>& plane, int w, int h) {
  const std::size_t pw = std::size_t(w) + 2 * kPad;
  for (int y = kPad; y < h + kPad; ++y) {
    T* row = plane.data() + std::size_t(y) * pw;
    std::fill_n(row, kPad, row[kPad]);
    std::fill_n(row + kPad + w, kPad, row[kPad + w - 1]);
  }
  for (int y = 0; y < kPad; ++y) {
    std::copy_n(plane.data() + std::size_t(kPad) * pw, pw, plane.data() + std::size_t(y) * pw);
    std::copy_n(plane.data() + std::size_t(kPad + h - 1) * pw, pw,
                plane.data() + std::size_t(kPad + h + y) * pw);
  }
}

// One row of local_snr's sums, each pixel's terms added in the order j, then i (rows of the
// window, then columns), as a per-pixel loop would: the same bits, with x innermost so that the
// loop vectorises. `value` and `high` are padded planes; `signal` and `power` hold w sums.
DARKROOM_PIXEL_KERNEL
void high_pass_row(const float* __restrict value, std::size_t pw, int y, int w,
                   double* __restrict mean, double* __restrict high) {
  std::fill_n(mean, w, 0.0);
  for (int j = -1; j <= 1; ++j)
    for (int i = -1; i <= 1; ++i) {
      const float* row = value + std::size_t(y + kPad + j) * pw + kPad + i;
      for (int x = 0; x < w; ++x) mean[x] += double(row[x]);
    }
  const float* centre = value + std::size_t(y + kPad) * pw + kPad;
  for (int x = 0; x < w; ++x) high[x] = double(centre[x]) - mean[x] / 9.0;
}

DARKROOM_PIXEL_KERNEL
void window_sums_row(const float* __restrict value, const double* __restrict high, std::size_t pw,
                     int y, int w, double* __restrict signal, double* __restrict power) {
  std::fill_n(signal, w, 0.0);
  std::fill_n(power, w, 0.0);
  for (int j = -2; j <= 2; ++j)
    for (int i = -2; i <= 2; ++i) {
      const std::size_t offset = std::size_t(y + kPad + j) * pw + std::size_t(kPad + i);
      const float* v = value + offset;
      const double* hp = high + offset;
      for (int x = 0; x < w; ++x) {
        signal[x] += double(v[x]);
        power[x] += hp[x] * hp[x];
      }
    }
}

}  // namespace

std::vector<float> local_snr(const Image& input, std::vector<float>* level_snr) {
  const int w = input.width, h = input.height, c = input.channels;
  if (c < 3) fail("local SNR: the input has {} channels, not RGB", c);
  const std::size_t n = input.pixel_count();
  const std::size_t pw = std::size_t(w) + 2 * kPad, padded_size = pw * (std::size_t(h) + 2 * kPad);
  std::vector<float> snr(n, INFINITY), signal_of, noise_of;
  std::vector<float> value(padded_size);  // the channel, non-finite samples as 0
  std::vector<double> high(padded_size);  // its 3×3 high-pass
  if (level_snr) level_snr->assign(n, INFINITY), signal_of.resize(n), noise_of.resize(n);
  for (int k = 0; k < 3; ++k) {
    parallel_for_rows(h, [&](int y0, int y1) {
      for (int y = y0; y < y1; ++y) {
        const float* in = input.pixels.data() + std::size_t(y) * w * c + k;
        float* row = value.data() + std::size_t(y + kPad) * pw + kPad;
        for (int x = 0; x < w; ++x) {
          const float v = in[std::size_t(x) * c];
          row[x] = std::isfinite(v) ? v : 0.0f;
        }
      }
    });
    pad_edges(value, w, h);
    parallel_for_rows(h, [&](int y0, int y1) {
      std::vector<double> mean(w);
      for (int y = y0; y < y1; ++y)
        high_pass_row(value.data(), pw, y, w, mean.data(),
                      high.data() + std::size_t(y + kPad) * pw + kPad);
    });
    pad_edges(high, w, h);
    parallel_for_rows(h, [&](int y0, int y1) {
      std::vector<double> signal(w), power(w);
      for (int y = y0; y < y1; ++y) {
        window_sums_row(value.data(), high.data(), pw, y, w, signal.data(), power.data());
        for (int x = 0; x < w; ++x) {
          const double mean_signal = signal[x] / 25.0;
          const double noise = std::sqrt(power[x] / 25.0 * 9.0 / 8.0);
          const double ratio =
              noise > 0 ? mean_signal / noise : (mean_signal > 0 ? INFINITY : 0.0);
          const std::size_t i = std::size_t(y) * w + x;
          snr[i] = std::min(snr[i], float(std::max(0.0, ratio)));
          if (level_snr) signal_of[i] = float(mean_signal), noise_of[i] = float(noise);
        }
      }
    });
    if (!level_snr) continue;
    // The level model: per half-stop of signal, the median relative noise of the pixels at that
    // level (texture and edges only raise a pixel's rms); a pixel's level SNR is one over it.
    const float largest_signal = parallel_reduce_rows(
        h, 0.0f,
        [&](int y0, int y1) {
          float m = 0;
          for (std::size_t i = std::size_t(y0) * w; i < std::size_t(y1) * w; ++i)
            if (std::isfinite(signal_of[i])) m = std::max(m, signal_of[i]);
          return m;
        },
        [](float a, float b) { return std::max(a, b); });
    const double largest = largest_signal > 0 ? double(largest_signal) : 1.0;
    const auto level_of = [&](float signal) { return level_bin(signal / largest); };
    // Each pixel's bin (level × noise), or −1 where it has no noise model, found in parallel; the
    // counting is then a pass of increments.
    std::vector<std::int32_t> bin(n);
    parallel_for_rows(h, [&](int y0, int y1) {
      for (std::size_t i = std::size_t(y0) * w; i < std::size_t(y1) * w; ++i)
        bin[i] = signal_of[i] > 0 && noise_of[i] > 0
                     ? level_of(signal_of[i]) * kNoiseBins + noise_bin(noise_of[i] / signal_of[i])
                     : -1;
    });
    std::vector<std::size_t> counts(std::size_t(kLevelBins) * kNoiseBins, 0), totals(kLevelBins, 0);
    for (std::int32_t b : bin)
      if (b >= 0) ++counts[std::size_t(b)], ++totals[std::size_t(b / kNoiseBins)];
    std::vector<float> level(kLevelBins, INFINITY);
    for (int l = 0; l < kLevelBins; ++l) {
      if (totals[std::size_t(l)] < kLevelMinPixels) continue;
      const double want = kLevelQuantile * double(totals[std::size_t(l)]);
      double seen = 0;
      for (int b = 0; b < kNoiseBins; ++b) {
        seen += double(counts[std::size_t(l) * kNoiseBins + std::size_t(b)]);
        if (seen >= want) {
          level[std::size_t(l)] = float(std::exp2(-(kNoiseLow + (b + 0.5) * kNoiseStep)));
          break;
        }
      }
    }
    parallel_for_rows(h, [&](int y0, int y1) {
      for (std::size_t i = std::size_t(y0) * w; i < std::size_t(y1) * w; ++i) {
        // No noise at all (a flat or black window): as the local estimate says.
        const float at = bin[i] >= 0 ? level[std::size_t(bin[i] / kNoiseBins)] : snr[i];
        (*level_snr)[i] = std::min((*level_snr)[i], at);
      }
    });
  }
  return snr;
}

CodeChange largest_code_change(const Image& a, const Image& b, const std::vector<float>& snr,
                               double threshold) {
  if (a.width != b.width || a.height != b.height || a.channels < 3 || b.channels < 3 ||
      snr.size() != a.pixel_count())
    fail("code change: the pictures are {}x{} and {}x{} with {} and {} channels, the SNR map "
         "has {} pixels", a.width, a.height, b.width, b.height, a.channels, b.channels,
         snr.size());
  CodeChange change;
  for (std::size_t i = 0; i < snr.size(); ++i) {
    if (!(snr[i] >= threshold)) continue;
    ++change.pixels;
    int largest = 0;
    for (int k = 0; k < 3; ++k)
      largest = std::max(
          largest,
          std::abs(int(quantize_8bit(a.pixels[i * std::size_t(a.channels) + std::size_t(k)])) -
                   int(quantize_8bit(b.pixels[i * std::size_t(b.channels) + std::size_t(k)]))));
    change.largest = std::max(change.largest, largest);
    if (largest > 2) ++change.over_two;
  }
  return change;
}

}  // namespace darkroom
