// Small hand-built and synthetic images for the tonemap tests, plus independent double-precision
// helpers (deliberately not the library's: the tests must not check the library against itself).
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "common/image.h"

namespace darkroom::testing {

// Every sample of `got` within `rel` of `want`, relative, with values under 1e-3 held to 1e-3·rel
// absolute.
inline void expect_close(const Image& got, const std::vector<double>& want, double rel) {
  ASSERT_EQ(got.pixels.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_NEAR(got.pixels[i], want[i], rel * std::max(1e-3, std::abs(want[i]))) << "sample " << i;
}

// An RGB image from a list of (R, G, B) triples, row-major.
inline Image rgb_image(int width, int height, const std::vector<float>& rgb) {
  Image image = Image::rgb(width, height);
  image.pixels.assign(rgb.begin(), rgb.end());
  return image;
}

// A synthetic HDR image with no exact zero: luminance rising over `stops` stops from 2^low_stop
// left to right, a colour that changes along each row and column, and a little deterministic
// noise (so many distinct values reach the statistics).
inline Image synthetic_hdr(int width, int height, double low_stop = -8.0, double stops = 24.0,
                           std::uint32_t seed = 7) {
  Image image = Image::rgb(width, height);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> noise(-0.25, 0.25);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double t = width > 1 ? double(x) / (width - 1) : 0.0;
      const double level = std::exp2(low_stop + stops * t + noise(rng));
      const double hue = 6.2831853 * (double(y) / std::max(1, height) + 0.37 * t);
      float* p = image.pixel(x, y);
      p[0] = float(level * (0.6 + 0.4 * std::cos(hue)));
      p[1] = float(level * (0.6 + 0.4 * std::cos(hue - 2.1)));
      p[2] = float(level * (0.6 + 0.4 * std::cos(hue + 2.1)));
    }
  }
  return image;
}

// R, G and B all exactly 0.
inline bool is_black(const float* p) { return p[0] == 0 && p[1] == 0 && p[2] == 0; }
inline std::size_t black_pixels(const Image& image) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < image.pixel_count(); ++i) n += is_black(image.pixels.data() + i * image.channels);
  return n;
}

inline Image scaled(const Image& image, float factor) {
  Image out = image;
  for (float& v : out.pixels) v *= factor;
  return out;
}

// Plain luminance in double with the given weights.
inline double lum_of(const float* p, double wr, double wg, double wb) {
  return wr * double(p[0]) + wg * double(p[1]) + wb * double(p[2]);
}

// Reinhard 2002 eq. 1 in double: exp(mean(log(δ + Lw))), black as 0; with δ = 0 (the default
// rule) the mean is over the Lw > 0 only, and an image with none gives 0.
inline double log_average_of(const std::vector<double>& lw, double delta) {
  double sum = 0;
  std::size_t n = 0;
  for (double l : lw) {
    if (delta == 0 && !(l > 0)) continue;
    sum += std::log(delta + std::max(l, 0.0));
    ++n;
  }
  return n ? std::exp(sum / double(n)) : 0.0;
}

// Plain IEC 61966-2-1 encoding and 8-bit quantisation, in double.
inline int srgb_8bit(double x) {
  if (!(x > 0)) x = 0;
  if (x > 1) x = 1;
  const double e = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return int(std::lround(e * 255.0));
}

}  // namespace darkroom::testing
