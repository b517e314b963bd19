// Noise amplification per luminance band (tonemap/noise_bands.h): the measure itself, the sensor
// noise it adds, and the figures it pins — in the dark bands the paper's Durand lifts a sensor's
// noise floor into view, the base floor (durand.h) keeps it as dark as the global operators do.
// The figures the README publishes come from tools/bench/bench_noise_bands.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "common/error.h"
#include "tonemap/noise_bands.h"
#include "tonemap/tone_operators.h"

namespace darkroom {
namespace {

TEST(NoiseBands, IdenticalImagesHaveNoNoiseAndEveryPixelIsInABand) {
  const Image probe = noise_band_probe(768, 16, 24.0);
  const std::vector<BandNoise> bands = noise_by_band(probe, probe, probe, probe, 2.0, 13);
  std::size_t counted = 0;
  for (const BandNoise& b : bands) {
    EXPECT_EQ(b.code_noise, 0.0) << b.top_stops;
    EXPECT_EQ(b.input_noise, 0.0) << b.top_stops;
    counted += b.pixels;
  }
  EXPECT_EQ(counted, probe.pixel_count());
  // The ramp falls evenly over 24 stops: each 2-stop band holds about a twelfth of it.
  for (int b = 1; b < 11; ++b) EXPECT_NEAR(double(bands[b].pixels), probe.pixel_count() / 12.0, 0.03 * probe.pixel_count()) << b;
  // An operator that halves every output moves its codes, not its noise.
  Image half = probe;
  for (float& v : half.pixels) v *= 0.5f;
  for (const BandNoise& b : noise_by_band(probe, probe, half, half)) EXPECT_EQ(b.code_noise, 0.0);
}

TEST(NoiseBands, SensorNoiseHasItsStatedShotAndReadNoise) {
  // Left half at the maximum (1), right half 20 stops below: shot noise 1% relative at the top;
  // below, the read floor 16 stops under the maximum dominates (σ = 2^-16 absolute).
  Image flat = Image::rgb(400, 100);
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 400; ++x)
      for (int c = 0; c < 3; ++c) flat.at(x, y, c) = x < 200 ? 1.0f : float(std::exp2(-20.0));
  const Image noisy = add_sensor_noise(flat, 16.0, 0.01, 3);
  double bright = 0, dark = 0, dark_mean = 0;
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 200; ++x) {
      bright += std::pow(noisy.at(x, y, 1) - 1.0, 2);
      dark_mean += noisy.at(x + 200, y, 1);
      dark += std::pow(double(noisy.at(x + 200, y, 1)), 2);
    }
  EXPECT_NEAR(std::sqrt(bright / 20000), 0.01, 0.0005);
  // The dark half: σ² = 0.01² · 1 · 2^-20 (shot) + 2^-32 (read), a Gaussian about 2^-20 clipped at
  // black: mean ~0.42σ, rms ~0.73σ (a rectified Gaussian: σ/sqrt(2π) and σ/sqrt(2) at μ = 0).
  const double sigma = std::sqrt(1e-4 * std::exp2(-20.0) + std::exp2(-32.0));
  EXPECT_NEAR(dark_mean / 20000, 0.42 * sigma, 0.04 * sigma);
  EXPECT_NEAR(std::sqrt(dark / 20000), 0.73 * sigma, 0.04 * sigma);
  EXPECT_EQ(add_sensor_noise(flat, 16.0, 0.01, 3).pixels, noisy.pixels) << "deterministic in its seed";
}

// The probe with a sensor's noise (read floor 20 stops below its maximum, shot noise 0.2% at the
// maximum), every operator; rms 8-bit code noise per 2-stop band below the maximum.
std::vector<BandNoise> probe_bands(ToneOperator op, const DurandParams& durand = {}) {
  const Image clean = noise_band_probe();
  const Image noisy = add_sensor_noise(clean, 20.0, 0.002);
  OperatorSettings settings;
  settings.durand = durand;
  Image clean_out = clean, noisy_out = noisy;
  apply_operator(op, clean_out, settings);
  apply_operator(op, noisy_out, settings);
  return noise_by_band(clean, noisy, clean_out, noisy_out);
}

TEST(NoiseBands, DurandsBaseFloorKeepsTheNoiseFloorAsDarkAsTheGlobalOperators) {
  DurandParams floor_only = DurandParams::paper();  // the floor alone on the paper's range
  floor_only.base_floor_stops = DurandParams{}.base_floor_stops;
  const std::vector<BandNoise> paper = probe_bands(ToneOperator::durand, DurandParams::paper());
  const std::vector<BandNoise> floored = probe_bands(ToneOperator::durand, floor_only);
  const std::vector<BandNoise> ours = probe_bands(ToneOperator::durand);
  const std::vector<BandNoise> reinhard = probe_bands(ToneOperator::reinhard);
  const std::vector<BandNoise> drago = probe_bands(ToneOperator::drago);
  for (int b = 0; b < 12; ++b)
    std::printf("[ measured ] band %2d-%2d stops: level/code noise  durand paper %5.1f/%5.1f  floored %5.1f/%5.1f  "
                "default %5.1f/%5.1f  reinhard %5.1f/%5.1f  drago %5.1f/%5.1f\n",
                2 * b, 2 * b + 2, paper[b].level, paper[b].code_noise, floored[b].level, floored[b].code_noise,
                ours[b].level, ours[b].code_noise, reinhard[b].level, reinhard[b].code_noise,
                drago[b].level, drago[b].code_noise);
  // Measured: the paper's Durand 68-109 codes of noise 16-24 stops below the maximum, at levels
  // 126-154; with the floor 3-11 codes at levels 0-24, as reinhard (2-9) and drago (4-12).
  for (int b = 8; b < 12; ++b) {
    EXPECT_GT(paper[b].code_noise, 60) << "band " << b;
    EXPECT_GT(paper[b].level, 100) << "band " << b;
    EXPECT_LT(floored[b].code_noise, 15) << "band " << b;
    EXPECT_LT(floored[b].level, 30) << "band " << b;
    EXPECT_LT(ours[b].code_noise, 15) << "band " << b;
    EXPECT_LT(reinhard[b].code_noise, 15) << "band " << b;
    EXPECT_LT(drago[b].code_noise, 15) << "band " << b;
  }
  // Where the probe is well exposed the floor changes little: the top 8 stops keep their noise low.
  for (int b = 0; b < 4; ++b) EXPECT_LT(floored[b].code_noise, 3) << "band " << b;
}

TEST(SignalToNoise, LocalEstimateOfWhiteNoiseAndARendersFromItsMoments) {
  // A flat field of 1 with 5% white noise per channel: SNR 20 (the smallest of three channels'
  // estimates over 25 pixels, a little below).
  Image flat = Image::rgb(128, 128);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (float& v : flat.pixels) v = float(1.0 + 0.05 * normal(rng));
  std::vector<float> snr = local_snr(flat);
  std::nth_element(snr.begin(), snr.begin() + snr.size() / 2, snr.end());
  EXPECT_NEAR(snr[snr.size() / 2], 20.0, 3.0);
  // A render's mean 2 and second moment 5 (per-sample variance 1): at 4 spp σ = 0.5, SNR 4.
  Image render(2, 1, {"R", "G", "B", "moment2.B", "moment2.G", "moment2.R"});
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 6; ++k) render.pixels[std::size_t(6 * i + k)] = k < 3 ? 2.0f : 5.0f;
  render.pixels[6 + 5] = 4.0f;  // the second pixel's R has no variance: its G and B decide
  for (float s : render_snr(render, 4)) EXPECT_FLOAT_EQ(s, 4.0f);
  EXPECT_THROW(render_snr(Image::rgb(2, 1), 4), UserError);
}

TEST(SignalToNoise, LargestCodeChangeCountsOnlyPixelsAtTheThreshold) {
  Image a = Image::rgb(3, 1), b = Image::rgb(3, 1);
  std::fill(a.pixels.begin(), a.pixels.end(), 0.5f);
  b = a;
  b.pixels[1] += 3.0f / 255;  // pixel 0, G: 3 codes at SNR 10
  b.pixels[5] += 9.0f / 255;  // pixel 1, B: 9 codes at SNR 9.9
  const CodeChange c = largest_code_change(a, b, {10.0f, 9.9f, 50.0f});
  EXPECT_EQ(c.pixels, 2u);
  EXPECT_EQ(c.largest, 3);
  EXPECT_EQ(c.over_two, 1u);
  EXPECT_EQ(largest_code_change(a, b, {10.0f, 10.0f, 50.0f}).largest, 9);
}

}  // namespace
}  // namespace darkroom
