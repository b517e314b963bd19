// Durand's noise floor (durand.h, detail_noise.h): the estimate of the finest detail's noise,
// and the two properties it is for — where a background's signal is at the noise, Durand lifts
// it no more than the global operator shows it; where the signal is ten times its noise, nothing
// changes. On synthetic images whose noise is known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "tonemap/detail_noise.h"
#include "tonemap/display_encoding.h"
#include "tonemap/noise_bands.h"
#include "tonemap/tone_operators.h"

namespace darkroom {
namespace {

constexpr double kLn10 = 2.302585092994046;

// Smooth texture with energy at every scale, as natural images have (octaves of bilinear value
// noise, each half as strong as the one above), spanning about 2:1 around 1.
Image textured(int width, int height, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> t(std::size_t(width) * height, 0.0);
  double amplitude = 0.5;
  for (int cell = 64; cell >= 2; cell /= 2, amplitude *= 0.5) {
    const int gw = width / cell + 2, gh = height / cell + 2;
    std::vector<double> grid(std::size_t(gw) * gh);
    for (double& g : grid) g = u(rng);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const double fx = double(x) / cell, fy = double(y) / cell;
        const int ix = int(fx), iy = int(fy);
        const double ax = fx - ix, ay = fy - iy;
        auto at = [&](int i, int j) { return grid[std::size_t(j) * gw + i]; };
        t[std::size_t(y) * width + x] +=
            amplitude * ((1 - ay) * ((1 - ax) * at(ix, iy) + ax * at(ix + 1, iy)) +
                         ay * ((1 - ax) * at(ix, iy + 1) + ax * at(ix + 1, iy + 1)));
      }
  }
  Image image = Image::rgb(width, height);
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int c = 0; c < 3; ++c) image.pixels[3 * i + c] = float(std::exp2(t[i]));
  return image;
}

// log10 planes of an image's luminance as durand sees them, for the estimate alone: the base
// is taken as the image itself, smoothed enough for a band (the estimate does not need more).
DetailNoise estimate(const Image& image) {
  const int w = image.width, h = image.height;
  std::vector<float> base(std::size_t(w) * h);
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < base.size(); ++i) {
    const float* p = image.pixels.data() + 3 * i;
    const double l = 0.27 * p[0] + 0.67 * p[1] + 0.06 * p[2];
    base[i] = l > 0 ? float(std::log10(l)) : -INFINITY;
    if (l > 0) lo = std::min(lo, double(base[i])), hi = std::max(hi, double(base[i]));
  }
  DetailNoise noise(lo, hi);
  for (int y = 0; y + DetailNoise::kRows <= h; y += DetailNoise::kRows) {
    const float *rgb[DetailNoise::kRows], *f[DetailNoise::kRows];
    for (int k = 0; k < DetailNoise::kRows; ++k) {
      rgb[k] = image.pixels.data() + std::size_t(y + k) * w * 3;
      f[k] = base.data() + std::size_t(y + k) * w;
    }
    noise.add_rows(rgb, 3, f, w);
  }
  return noise;
}

TEST(DetailNoise, WhiteNoiseIsMeasuredAndTextureIsNot) {
  // A flat field with 5% relative noise per channel: n = 0.05 / ln 10 (the histogram's bins are
  // sixteenth decades, 15%).
  Image flat = Image::rgb(256, 256);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (float& v : flat.pixels) v = float(std::exp(0.05 * normal(rng)));
  double largest = 0;
  for (const DetailNoise::Band& b : estimate(flat).bands()) largest = std::max(largest, b.noise);
  EXPECT_NEAR(largest, 0.05 / kLn10, 0.2 * 0.05 / kLn10);
  // Texture of the same image's spread at the pixel scale and more above: no noise in it.
  const Image texture = textured(256, 256, 9);
  for (const DetailNoise::Band& b : estimate(texture).bands())
    EXPECT_LT(b.noise, 0.005) << "band at " << b.low << " (" << b.blocks << " blocks)";
  EXPECT_EQ(estimate(texture).floor(10), -INFINITY);
  // The floor: the noisy field has SNR 1 / 0.05 = 20 > 10: none; at SNR 40 it is noisy.
  EXPECT_EQ(estimate(flat).floor(10), -INFINITY);
  EXPECT_GT(estimate(flat).floor(40), -INFINITY);
}

// A still life as a sensor records it: a wall falling from 2^-11 to 2^-19 of the flame, left to
// right (read noise 2^-17 of the top: the wall's signal from 64 times its noise down to a quarter
// of it), a textured object at 2^-6, a small flame at 1, shot noise 0.05% at the top, and 0.3% of
// the pixels black.
struct StillLife {
  Image clean, noisy;
  double top, read, shot;
};
StillLife still_life() {
  const int w = 256, h = 192;
  StillLife s{Image::rgb(w, h), {}, 0, 0, 0.0005};
  const Image texture = textured(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double l = std::exp2(-11.0 - 8.0 * x / (w - 1));
      if (x >= 150 && x < 200 && y >= 40) l = std::exp2(-6.0) * texture.pixel(x, y)[1];
      if (x >= 170 && x < 176 && y >= 20 && y < 34) l = 1.0;
      float* p = s.clean.pixel(x, y);
      p[0] = float(l * 1.1), p[1] = float(l), p[2] = float(l * 0.8);
    }
  s.top = 1.0 * (0.27 * 1.1 + 0.67 + 0.06 * 0.8);
  s.read = s.top * std::exp2(-17.0);
  s.noisy = add_sensor_noise(s.clean, 17.0, s.shot, 11);
  std::mt19937 rng(13);
  std::uniform_int_distribution<std::size_t> pick(0, s.noisy.pixel_count() - 1);
  for (std::size_t k = 0; k < s.noisy.pixel_count() * 3 / 1000; ++k) {
    float* p = s.noisy.pixels.data() + 3 * pick(rng);
    p[0] = p[1] = p[2] = 0.0f;
  }
  return s;
}

Image encoded(Image image, ToneOperator op, const OperatorSettings& settings) {
  apply_operator(op, image, settings);
  encode_display(image, {});
  return image;
}

TEST(DurandNoiseFloor, ANoisyBackgroundIsNotLiftedPastTheGlobalOperatorsNoise) {
  const StillLife s = still_life();
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  const DarkBandNoise reinhard =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::reinhard, {}));
  const DarkBandNoise durand =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::durand, floor));
  const DarkBandNoise lifted =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::durand, off));
  std::printf(
      "[ measured ] darkest tenth, level / noise (codes): reinhard %.1f / %.2f, durand "
      "--noise-snr 10 %.1f / %.2f, durand %.1f / %.2f\n",
      reinhard.level, reinhard.noise, durand.level, durand.noise, lifted.level, lifted.noise);
  EXPECT_LE(durand.noise, 1.5 * reinhard.noise);
  EXPECT_GT(lifted.noise, 2 * reinhard.noise);  // without the floor the wall is lifted
}

TEST(DurandNoiseFloor, NothingChangesWhereTheSignalIsTenTimesItsNoise) {
  const StillLife s = still_life();
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  const Image with = encoded(s.noisy, ToneOperator::durand, floor);
  const Image without = encoded(s.noisy, ToneOperator::durand, off);
  int largest = 0, largest_noisy = 0;
  std::size_t clean_pixels = 0;
  for (std::size_t i = 0; i < s.clean.pixel_count(); ++i) {
    double snr = INFINITY;
    for (int c = 0; c < 3; ++c) {
      const double l = s.clean.pixels[3 * i + c];
      snr = std::min(snr, l / std::sqrt(s.shot * s.shot * s.top * l + s.read * s.read));
    }
    int change = 0;
    for (int c = 0; c < 3; ++c)
      change = std::max(change, std::abs(int(quantize_8bit(with.pixels[3 * i + c])) -
                                         int(quantize_8bit(without.pixels[3 * i + c]))));
    if (snr >= 10) {
      ++clean_pixels;
      largest = std::max(largest, change);
    } else {
      largest_noisy = std::max(largest_noisy, change);
    }
  }
  std::printf("[ measured ] largest change: %d codes where SNR >= 10 (%zu pixels), %d below\n",
              largest, clean_pixels, largest_noisy);
  EXPECT_GT(clean_pixels, s.clean.pixel_count() / 4);
  EXPECT_LE(largest, 2);
  EXPECT_GT(largest_noisy, 10);  // the floor did act on the noisy wall
}

TEST(DurandNoiseFloor, CleanImagesAreMappedBitForBitAsWithoutIt) {
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  for (const Image& clean : {noise_band_probe(512, 64, 24.0), textured(200, 150, 21)}) {
    Image with = clean, without = clean;
    const Attributes a = apply_operator(ToneOperator::durand, with, floor);
    apply_operator(ToneOperator::durand, without, off);
    EXPECT_EQ(std::get<std::string>(a.at("durand:noiseFloor")), "none");
    EXPECT_EQ(with.pixels, without.pixels);
  }
}

}  // namespace
}  // namespace darkroom
