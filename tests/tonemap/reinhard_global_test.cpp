// Reinhard et al. 2002 global operator against the paper's equations evaluated here in double.
#include "tonemap/reinhard_global.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

// Eqs. 1–4 written out plainly: the expected output image, in double.
std::vector<double> reference_reinhard(const Image& in, double wr, double wg, double wb, double key,
                                       double white /* <= 0: largest scaled luminance */, double delta,
                                       double* key_out = nullptr, double* white_out = nullptr) {
  const std::size_t n = in.pixel_count();
  const int c = in.channels;
  std::vector<double> lw(n);
  double lw_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lw[i] = testing::lum_of(&in.pixels[i * c], wr, wg, wb);
    lw_max = std::max(lw_max, lw[i]);
  }
  const double lw_bar = testing::log_average_of(lw, delta);  // eq. 1
  const double l_white = white > 0 ? white : key / lw_bar * lw_max;
  if (key_out) *key_out = key;
  if (white_out) *white_out = l_white;
  std::vector<double> out(in.pixels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double l = key / lw_bar * lw[i];                                   // eq. 2
    const double ld = l * (1 + l / (l_white * l_white)) / (1 + l);           // eq. 4
    for (int k = 0; k < 3; ++k) out[i * c + k] = lw[i] > 0 ? in.pixels[i * c + k] * ld / lw[i] : 0.0;
    if (c == 4) out[i * c + 3] = in.pixels[i * c + 3];
  }
  return out;
}

// Relative tolerance against the double-precision reference of the paper's equations.
constexpr double kReinhardTolerance = 2e-6;

Image hand_built() {
  // 3 x 2: a black pixel, a dim red, mid grey, a bright blue, a highlight, a dark green.
  return testing::rgb_image(3, 2, {0, 0, 0, 0.02f, 0.001f, 0.001f, 0.18f, 0.18f, 0.18f,  //
                                   0.5f, 1.0f, 9.0f, 40.0f, 35.0f, 30.0f, 0.0005f, 0.003f, 0.0002f});
}

TEST(ReinhardGlobal, MatchesEquationsOneToFourWithDefaults) {
  const Image in = hand_built();
  const ToneMapped tm = reinhard_global(in);
  double white = 0;
  testing::expect_close(tm.image, reference_reinhard(in, 0.27, 0.67, 0.06, 0.18, 0, kLogAverageDelta, nullptr, &white), kReinhardTolerance);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("reinhard:Lwhite")), white, 1e-6 * white);
  EXPECT_EQ(std::get<double>(tm.parameters.at("reinhard:key")), 0.18);
  EXPECT_EQ(std::get<std::string>(tm.parameters.at("reinhard:lumWeights")), "reinhard");
  EXPECT_EQ(std::get<int>(tm.parameters.at("reinhard:auto")), 0);
  EXPECT_EQ(tm.image.width, 3);
  EXPECT_EQ(tm.image.channel_names, in.channel_names);
  // The black pixel stays exactly black.
  EXPECT_EQ(tm.image.pixels[0], 0.0f);
  EXPECT_EQ(tm.image.pixels[1], 0.0f);
  EXPECT_EQ(tm.image.pixels[2], 0.0f);
}

TEST(ReinhardGlobal, MatchesEquationsWithOtherKeyWhiteAndWeights) {
  const Image in = hand_built();
  ReinhardGlobalParams p;
  p.key = 0.36;
  p.white = 2.5;
  p.weights = kRec709Weights;
  p.delta = kPaperLogAverageDelta;  // the paper's rule, one option away
  testing::expect_close(reinhard_global(in, p).image, reference_reinhard(in, 0.2126, 0.7152, 0.0722, 0.36, 2.5, 1e-6), kReinhardTolerance);
}

TEST(ReinhardGlobal, DefaultWhiteMapsTheBrightestPixelToOne) {
  const Image in = hand_built();
  const ToneMapped tm = reinhard_global(in);
  const float* p = tm.image.pixel(1, 1);  // the highlight
  EXPECT_NEAR(0.27 * p[0] + 0.67 * p[1] + 0.06 * p[2], 1.0, 1e-6);
}

TEST(ReinhardGlobal, AlphaPassesThroughAndWindowsAreKept) {
  Image in = Image::rgba(2, 1);
  in.pixels = {1, 0.5f, 0.25f, 0.3f, 0, 0, 0, 0.7f};
  in.display_window = {-1, -2, 10, 10};
  in.data_window = {3, 4, 2, 1};
  const ToneMapped tm = reinhard_global(in);
  EXPECT_EQ(tm.image.pixels[3], 0.3f);
  EXPECT_EQ(tm.image.pixels[7], 0.7f);
  EXPECT_EQ(tm.image.display_window, in.display_window);
  EXPECT_EQ(tm.image.data_window, in.data_window);
  testing::expect_close(tm.image, reference_reinhard(in, 0.27, 0.67, 0.06, 0.18, 0, kLogAverageDelta), kReinhardTolerance);
}

TEST(ReinhardGlobal, LuminanceOutputIsWithinZeroOneAndMonotonic) {
  Image ramp = Image::rgb(200, 1);
  for (int x = 0; x < 200; ++x) {
    const float v = float(std::exp2(-10 + 0.1 * x));
    ramp.at(x, 0, 0) = 0.8f * v, ramp.at(x, 0, 1) = v, ramp.at(x, 0, 2) = 1.3f * v;
  }
  for (bool automatic : {false, true}) {
    ReinhardGlobalParams p;
    p.auto_estimate = automatic;
    const ToneMapped tm = reinhard_global(ramp, p);
    double previous = -1;
    for (int x = 0; x < 200; ++x) {
      const float* q = tm.image.pixel(x, 0);
      const double ld = 0.27 * q[0] + 0.67 * q[1] + 0.06 * q[2];
      EXPECT_GE(ld, previous) << "x = " << x << (automatic ? " auto" : "");
      if (!automatic) {
        EXPECT_LE(ld, 1.0 + 1e-6);
      }
      EXPECT_GE(ld, 0.0);
      previous = ld;
    }
  }
}

TEST(ReinhardGlobal, DegenerateImagesGiveFiniteOutputs) {
  std::vector<Image> images = {Image::rgb(1, 1), Image::rgb(7, 1), Image::rgb(1, 7), Image::rgb(5, 4)};
  images[0].pixels = {0.3f, 0.2f, 0.1f};
  for (std::size_t i = 0; i < images[1].pixels.size(); ++i) images[1].pixels[i] = float(i + 1);
  for (std::size_t i = 0; i < images[2].pixels.size(); ++i) images[2].pixels[i] = float(i) * 0.01f;
  Image constant = Image::rgb(4, 3);
  std::fill(constant.pixels.begin(), constant.pixels.end(), 2.5f);
  images.push_back(constant);
  images.push_back(Image::rgb(6, 6));  // all black
  for (const Image& in : images) {
    for (bool automatic : {false, true}) {
      ReinhardGlobalParams p;
      p.auto_estimate = automatic;
      const ToneMapped tm = reinhard_global(in, p);
      ASSERT_EQ(tm.image.pixels.size(), in.pixels.size());
      for (float v : tm.image.pixels) EXPECT_TRUE(std::isfinite(v)) << in.width << "x" << in.height;
      for (const auto& [name, value] : tm.parameters) {
        if (const double* d = std::get_if<double>(&value)) {
          EXPECT_TRUE(std::isfinite(*d)) << name;
        }
      }
    }
  }
  // An all-black image stays black, and a constant one is one colour.
  const ToneMapped black = reinhard_global(Image::rgb(6, 6));
  for (float v : black.image.pixels) EXPECT_EQ(v, 0.0f);
  const ToneMapped flat = reinhard_global(constant);
  for (float v : flat.image.pixels) EXPECT_EQ(v, flat.image.pixels[0]);
}

TEST(ReinhardGlobal, AutoParametersOnAKnownImage) {
  // Grey pixels whose luminances are 2^(k/8), k = 0 … 160 (20 stops), plus a few black pixels
  // (left out of the percentiles) and an outlier far above (cut by the 99th percentile).
  std::vector<float> rgb;
  std::vector<double> positive;
  for (int k = 0; k <= 160; ++k) {
    const double v = std::exp2(k / 8.0) * 0.001;
    for (int j = 0; j < 3; ++j) rgb.push_back(float(v));
    positive.push_back(0.27 * double(float(v)) + 0.67 * double(float(v)) + 0.06 * double(float(v)));
  }
  for (int j = 0; j < 9; ++j) rgb.push_back(0.0f);
  for (int j = 0; j < 3; ++j) rgb.push_back(1e6f);
  positive.push_back(1e6 * (0.27 + 0.67 + 0.06));
  const int n = int(rgb.size() / 3);
  const Image in = testing::rgb_image(n, 1, rgb);

  // Expected, from the JGT paper, here with plain sorting and type-7 interpolation.
  std::sort(positive.begin(), positive.end());
  auto pct = [&](double p) {
    const double h = p / 100 * double(positive.size() - 1);
    const std::size_t lo = std::size_t(h);
    return positive[lo] + (h - double(lo)) * (positive[std::min(lo + 1, positive.size() - 1)] - positive[lo]);
  };
  const double l_min = pct(1), l_max = pct(99);
  std::vector<double> lw(n);
  for (int i = 0; i < n; ++i) lw[i] = testing::lum_of(&rgb[3 * i], 0.27, 0.67, 0.06);
  const double l_bar = testing::log_average_of(lw, kLogAverageDelta);
  const double key =
      0.18 * std::pow(4.0, (2 * std::log2(l_bar) - std::log2(l_min) - std::log2(l_max)) / (std::log2(l_max) - std::log2(l_min)));
  const double white = 1.5 * std::pow(2.0, std::log2(l_max) - std::log2(l_min) - 5);

  ReinhardGlobalParams p;
  p.auto_estimate = true;
  const ToneMapped tm = reinhard_global(in, p);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("reinhard:Lmin")), l_min, 1e-6 * l_min);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("reinhard:LmaxRobust")), l_max, 1e-6 * l_max);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("reinhard:key")), key, 1e-6 * key);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("reinhard:Lwhite")), white, 1e-5 * white);
  EXPECT_EQ(std::get<std::string>(tm.parameters.at("reinhard:percentiles")), "1,99");
  EXPECT_EQ(std::get<int>(tm.parameters.at("reinhard:auto")), 1);
  testing::expect_close(tm.image, reference_reinhard(in, 0.27, 0.67, 0.06, key, white, kLogAverageDelta), 2e-5);

  // An explicit Lwhite still wins over the estimate.
  p.white = 3.0;
  EXPECT_EQ(std::get<double>(reinhard_global(in, p).parameters.at("reinhard:Lwhite")), 3.0);
}

TEST(ReinhardGlobal, AutoEstimateFormula) {
  // Log-average in the middle of the log range: the key stays 0.18.
  ReinhardAutoEstimate e = reinhard_auto_estimate(std::exp2(3.0), std::exp2(-2.0), std::exp2(8.0));
  EXPECT_NEAR(e.key, 0.18, 1e-12);
  EXPECT_NEAR(e.white, 1.5 * std::exp2(10.0 - 5.0), 1e-9);
  // At the top of the range: 0.18 · 4 (a bright, high-key scene).
  e = reinhard_auto_estimate(std::exp2(8.0), std::exp2(-2.0), std::exp2(8.0));
  EXPECT_NEAR(e.key, 0.72, 1e-12);
  // At the bottom: 0.18 / 4.
  EXPECT_NEAR(reinhard_auto_estimate(0.25, 0.25, 1024.0).key, 0.045, 1e-12);
  // No range (a flat image): the default key.
  EXPECT_EQ(reinhard_auto_estimate(2.0, 2.0, 2.0).key, 0.18);
}

TEST(ReinhardGlobal, RejectsBadParametersAndNonColourImages) {
  ReinhardGlobalParams p;
  p.key = 0;
  EXPECT_THROW(reinhard_global(hand_built(), p), UserError);
  p = {};
  p.white = -1.0;
  EXPECT_THROW(reinhard_global(hand_built(), p), UserError);
  p = {};
  p.auto_low_percentile = 60;
  p.auto_high_percentile = 40;
  EXPECT_THROW(reinhard_global(hand_built(), p), UserError);
  Image y(2, 2, {"Y"});
  EXPECT_THROW(reinhard_global(y), UserError);
}

}  // namespace
}  // namespace darkroom
