// Durand's smoothing of lifted noise (durand.h --noise-snr, lifted_noise.h), and the two
// properties it is for: where a background's signal is at the noise, Durand shows it no noisier
// than 1.5 times the global operator does; where the signal is ten times its noise, nothing
// changes by more than 2 codes. On synthetic images whose noise is known.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "tonemap/lifted_noise.h"
#include "tonemap/display_encoding.h"
#include "tonemap/noise_bands.h"
#include "tonemap/tone_operators.h"

namespace darkroom {
namespace {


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
  off.durand = DurandParams::paper();  // the paper's mapping: 5:1 over the min-max base range
  const DarkBandNoise reinhard =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::reinhard, {}));
  const DarkBandNoise durand =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::durand, floor));
  const DarkBandNoise lifted =
      dark_band_noise(s.noisy, encoded(s.noisy, ToneOperator::durand, off));
  std::printf(
      "[ measured ] darkest tenth, level / noise (codes): reinhard %.1f / %.2f, durand "
      "%.1f / %.2f, durand --paper %.1f / %.2f\n",
      reinhard.level, reinhard.noise, durand.level, durand.noise, lifted.level, lifted.noise);
  EXPECT_LE(durand.noise, 1.5 * reinhard.noise);
  EXPECT_GT(lifted.noise, 2 * reinhard.noise);  // the paper's mapping lifts the wall
}

TEST(DurandNoiseFloor, NothingChangesWhereTheSignalIsTenTimesItsNoise) {
  const StillLife s = still_life();
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  off.durand.noise_snr = 0;  // the same mapping without the smoothing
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
  // A smooth ramp over 24 stops and texture ten times brighter than its noise-free neighbours
  // differ: the texture's local SNR (texture counts as noise there) is under 10 in places, so
  // only the ramp is required to be untouched; the texture may change where it is that rough.
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  off.durand.noise_snr = 0;  // the same mapping without the smoothing
  Image with = noise_band_probe(512, 64, 24.0), without = with;
  const Attributes a = apply_operator(ToneOperator::durand, with, floor);
  apply_operator(ToneOperator::durand, without, off);
  EXPECT_EQ(std::get<int>(a.at("durand:noiseSmoothed")), 0);
  EXPECT_EQ(with.pixels, without.pixels);
}

// A noisy dark region beside a clean bright one, apart (no base band or window shared): the
// dark region's noise is bounded, the bright region's pixels are unchanged within 2 codes, and
// the pixels of the dark region whose own signal is ten times its noise are left alone too.
TEST(DurandNoiseFloor, NoisyDarkRegionSmoothedCleanBrightRegionKept) {
  const int w = 192, h = 96;
  Image clean = Image::rgb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Left: a dark wall 2^-11 to 2^-9 of the right half's level; right: a
      // bright textured object (clean: no noise added there).
      const bool bright = x >= w / 2;
      const double l = bright ? 0.5 * (1.2 + std::sin(0.3 * x) * std::cos(0.2 * y))
                              : std::exp2(-11.0 + 2.0 * y / (h - 1));
      float* p = clean.pixel(x, y);
      p[0] = float(l), p[1] = float(0.9 * l), p[2] = float(0.8 * l);
    }
  Image noisy = clean;
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w / 2; ++x)  // 30% relative noise on the wall only
      for (int c = 0; c < 3; ++c) {
        float& v = noisy.pixel(x, y)[c];
        v = float(std::max(0.0, v * (1.0 + 0.3 * normal(rng))));
      }
  OperatorSettings floor, off;
  floor.durand.noise_snr = 10;
  off.durand.noise_snr = 0;  // the same mapping without the smoothing
  const Image with = encoded(noisy, ToneOperator::durand, floor);
  const Image without = encoded(noisy, ToneOperator::durand, off);
  const DarkBandNoise reinhard =
      dark_band_noise(noisy, encoded(noisy, ToneOperator::reinhard, {}));
  const DarkBandNoise smoothed = dark_band_noise(noisy, with);
  const DarkBandNoise lifted = dark_band_noise(noisy, without);
  int largest_bright = 0;
  for (int y = 0; y < h; ++y)
    for (int x = w / 2; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::size_t i = (std::size_t(y) * w + std::size_t(x)) * 3 + std::size_t(c);
        largest_bright = std::max(largest_bright, std::abs(int(quantize_8bit(with.pixels[i])) -
                                                           int(quantize_8bit(without.pixels[i]))));
      }
  OperatorSettings paper;
  paper.durand = DurandParams::paper();
  const DarkBandNoise papers = dark_band_noise(noisy, encoded(noisy, ToneOperator::durand, paper));
  std::printf("[ measured ] darkest tenth noise (codes): reinhard %.2f, durand --paper %.2f, "
              "durand --noise-snr 0 %.2f, durand %.2f; largest change on the bright side %d codes\n",
              reinhard.noise, papers.noise, lifted.noise, smoothed.noise, largest_bright);
  EXPECT_GT(papers.noise, 2 * reinhard.noise);  // the paper's mapping lifts the wall's noise
  EXPECT_LE(smoothed.noise, 1.5 * reinhard.noise);
  EXPECT_LE(largest_bright, 2);
}

// A textured dark object whose signal is far above its noise (texture, not noise, lowers its
// local SNR) beside a clean flat patch three times its size at its level (the level is mostly
// clean), a noisy wall far below it, and a bright sky
// over more than half the image: the object must not change, the wall must be smoothed. With the
// local SNR alone (noise_by_level = false) the texture is taken for noise and smoothed.
TEST(DurandNoiseFloor, ATexturedDarkRegionWhoseSignalIsTenTimesItsNoiseIsKept) {
  const int w = 256, h = 128, sky = 112;
  Image in = Image::rgb(w, h);
  std::vector<bool> textured(in.pixel_count(), false);
  std::mt19937 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double l = 1.0, noise = 0.002;
      if (x < sky && y < h / 2) {
        l = std::exp2(-12.0), noise = 0.3;  // the wall: SNR about 3
      } else if (x < sky) {
        l = std::exp2(-6.0);
        if (x >= 3 * sky / 4) {  // the object: 25% texture at the pixel scale, 0.2% noise
          l *= 1.0 + 0.25 * std::sin(2.1 * x) * std::sin(1.7 * y);
          textured[std::size_t(y) * w + x] = true;
        }
      }
      for (int c = 0; c < 3; ++c)
        in.pixel(x, y)[c] = float(std::max(0.0, l * (1.0 - 0.1 * c) * (1.0 + noise * normal(rng))));
    }
  OperatorSettings smoothed, local_only, off;
  local_only.durand.noise_by_level = false;
  off.durand.noise_snr = 0;
  const Image with = encoded(in, ToneOperator::durand, smoothed);
  const Image local = encoded(in, ToneOperator::durand, local_only);
  const Image without = encoded(in, ToneOperator::durand, off);
  int object = 0, object_local = 0;
  double wall = 0, wall_off = 0;
  std::size_t wall_pixels = 0;
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < sky - 1; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      for (int c = 0; c < 3; ++c) {
        const int a = quantize_8bit(with.pixels[3 * i + c]), b = quantize_8bit(without.pixels[3 * i + c]);
        if (textured[i]) {
          object = std::max(object, std::abs(a - b));
          object_local = std::max(object_local, std::abs(int(quantize_8bit(local.pixels[3 * i + c])) - b));
        }
      }
      if (y < h / 2 - 2 && y > 2 && x > 2 && x < sky - 3) {  // the wall's high-pass, green
        auto hp = [&](const Image& im) {
          double mean = 0;
          for (int j = -1; j <= 1; ++j)
            for (int u = -1; u <= 1; ++u) mean += quantize_8bit(im.pixel(x + u, y + j)[1]);
          return quantize_8bit(im.pixel(x, y)[1]) - mean / 9.0;
        };
        wall += hp(with) * hp(with), wall_off += hp(without) * hp(without), ++wall_pixels;
      }
    }
  wall = std::sqrt(wall / double(wall_pixels)), wall_off = std::sqrt(wall_off / double(wall_pixels));
  std::printf("[ measured ] textured object: largest change %d codes (local SNR alone: %d); wall "
              "noise %.2f codes (unsmoothed %.2f)\n", object, object_local, wall, wall_off);
  EXPECT_LE(object, 2);
  EXPECT_GT(object_local, 2);  // the property can fail: the local SNR alone changes the object
  EXPECT_LT(wall, 0.7 * wall_off);
}

TEST(LiftedNoise, WeightIsOneUnderTheRampZeroAtTheThreshold) {
  LiftedNoiseParams p;  // snr 10, ramp 0.8
  EXPECT_EQ(lifted_noise_weight(0.0f, p), 1.0f);
  EXPECT_EQ(lifted_noise_weight(8.0f, p), 1.0f);
  EXPECT_EQ(lifted_noise_weight(10.0f, p), 0.0f);
  EXPECT_EQ(lifted_noise_weight(INFINITY, p), 0.0f);
  EXPECT_GT(lifted_noise_weight(9.0f, p), 0.0f);
  EXPECT_LT(lifted_noise_weight(9.0f, p), 1.0f);
}

TEST(LiftedNoise, WhiteNoiseIsReducedAndAnEdgeIsKept) {
  // Half a picture at 0.04 and half at 0.64 (an edge of 16:1), each with 30% noise (SNR 3.3).
  const int w = 64, h = 32;
  Image picture = Image::rgb(w, h);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        picture.pixel(x, y)[c] =
            float(std::max(0.0, (x < w / 2 ? 0.04 : 0.64) * (1 + 0.3 * normal(rng))));
  const Image before = picture;
  const std::vector<float> weight(picture.pixel_count(), 1.0f);
  EXPECT_GT(smooth_lifted_noise(picture, weight), picture.pixel_count() / 2);
  double rms_before = 0, rms_after = 0;
  int n = 0;
  for (int y = 2; y < h - 2; ++y)
    for (int x = 2; x < w / 2 - 3; ++x, ++n) {
      const double a = before.pixel(x, y)[1] / 0.04 - 1, b = picture.pixel(x, y)[1] / 0.04 - 1;
      rms_before += a * a, rms_after += b * b;
    }
  EXPECT_LT(std::sqrt(rms_after / n), 0.5 * std::sqrt(rms_before / n));
  // Across the edge no bright value leaks into the dark side: the column next to it keeps its
  // mean (one bright neighbour of 25 at full weight would add 0.024).
  double column = 0;
  for (int y = 0; y < h; ++y) column += picture.pixel(w / 2 - 1, y)[1] / h;
  EXPECT_LT(column, 0.05);
  // Weight 0: nothing changes.
  Image untouched = before;
  EXPECT_EQ(smooth_lifted_noise(untouched, std::vector<float>(before.pixel_count(), 0.0f)), 0u);
  EXPECT_EQ(untouched.pixels, before.pixels);
}

}  // namespace
}  // namespace darkroom
