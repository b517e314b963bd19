// Noise amplification per luminance band. See noise_bands.h.
#include "tonemap/noise_bands.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "common/error.h"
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

}  // namespace darkroom
