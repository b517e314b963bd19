// Drago et al. 2003 against its eq. 4 evaluated here in double.
#include "tonemap/drago.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

std::vector<double> reference_drago(const Image& in, double wr, double wg, double wb, double b, double ld_max,
                                    double exposure, double delta = kLogAverageDelta) {
  const std::size_t n = in.pixel_count();
  const int c = in.channels;
  std::vector<double> lw(n);
  double lw_max = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lw[i] = testing::lum_of(&in.pixels[i * c], wr, wg, wb);
    lw_max = std::max(lw_max, lw[i]);
  }
  const double lwa = testing::log_average_of(lw, delta);  // world adaptation luminance
  const double lwmax = exposure * lw_max / lwa;
  std::vector<double> out(in.pixels.size());
  for (std::size_t i = 0; i < n; ++i) {
    const double l = exposure * lw[i] / lwa;
    const double ld = (ld_max * 0.01 / std::log10(lwmax + 1)) * std::log(l + 1) /
                      std::log(2 + 8 * std::pow(l / lwmax, std::log(b) / std::log(0.5)));
    for (int k = 0; k < 3; ++k) out[i * c + k] = lw[i] > 0 ? in.pixels[i * c + k] * ld / lw[i] : 0.0;
    if (c == 4) out[i * c + 3] = in.pixels[i * c + 3];
  }
  return out;
}

// Relative tolerance against the double-precision reference of the paper's equations.
constexpr double kDragoTolerance = 5e-6;

Image hand_built() {
  return testing::rgb_image(3, 2, {0, 0, 0, 0.02f, 0.001f, 0.001f, 0.18f, 0.18f, 0.18f,  //
                                   0.5f, 1.0f, 9.0f, 40.0f, 35.0f, 30.0f, 0.0005f, 0.003f, 0.0002f});
}

TEST(Drago, MatchesEquationFourWithDefaults) {
  const Image in = hand_built();
  const ToneMapped tm = drago(in);
  testing::expect_close(tm.image, reference_drago(in, 20.0 / 61, 40.0 / 61, 1.0 / 61, 0.85, 100, 1), kDragoTolerance);
  EXPECT_EQ(tm.image.pixels[0], 0.0f);  // black stays black
  EXPECT_EQ(std::get<double>(tm.parameters.at("drago:bias")), 0.85);
  EXPECT_EQ(std::get<double>(tm.parameters.at("drago:Ldmax")), 100.0);
  EXPECT_EQ(std::get<double>(tm.parameters.at("drago:exposure")), 1.0);
  EXPECT_EQ(std::get<std::string>(tm.parameters.at("drago:lumWeights")), "drago");
  EXPECT_GT(std::get<double>(tm.parameters.at("drago:logAverage")), 0.0);
}

TEST(Drago, MatchesEquationFourWithOtherParameters) {
  const Image in = hand_built();
  for (bool exact : {false, true}) {
    for (double b : {0.5, 0.7, 1.0}) {
      DragoParams p;
      p.bias = b;
      p.ld_max = 180;
      p.exposure = 2.5;
      p.weights = kReinhardWeights;
      p.exact = exact;
      p.delta = kPaperLogAverageDelta;  // the paper's rule, one option away
      testing::expect_close(drago(in, p).image, reference_drago(in, 0.27, 0.67, 0.06, b, 180, 2.5, 1e-6),
                            kDragoTolerance);
    }
  }
}

// A grey ramp over `stops` stops from 2^low, with a coloured tint, every pixel a different
// luminance (most between the table's nodes).
Image ramp(int n, double low, double stops) {
  Image in = Image::rgb(n, 1);
  for (int x = 0; x < n; ++x) {
    const float v = float(std::exp2(low + stops * x / (n - 1)));
    in.at(x, 0, 0) = 1.1f * v, in.at(x, 0, 1) = v, in.at(x, 0, 2) = 0.8f * v;
  }
  return in;
}

TEST(Drago, TableMatchesEquationFourAcrossSixtyStops) {
  // The table's whole point is that it is indistinguishable from eq. 4: against the double
  // reference it must meet the same tolerance as the direct evaluation, over a range wider than
  // any photograph and for biases that bend the curve most.
  const Image in = ramp(20011, -30.0, 60.0);
  for (double b : {0.5, 0.85, 1.0}) {
    DragoParams p;
    p.bias = b;
    const ToneMapped tm = drago(in, p);
    EXPECT_EQ(std::get<std::string>(tm.parameters.at("drago:evaluation")), "table");
    testing::expect_close(tm.image, reference_drago(in, 20.0 / 61, 40.0 / 61, 1.0 / 61, b, 100, 1),
                          kDragoTolerance);
    // And against the direct path, which shares the table's float arithmetic at the nodes.
    p.exact = true;
    const ToneMapped direct = drago(in, p);
    EXPECT_EQ(std::get<std::string>(direct.parameters.at("drago:evaluation")), "direct");
    double worst = 0;
    for (std::size_t i = 0; i < tm.image.pixels.size(); ++i)
      worst = std::max(worst, std::abs(double(tm.image.pixels[i]) - direct.image.pixels[i]) /
                                  std::max(1e-30, double(direct.image.pixels[i])));
    std::printf("[ measured ] bias %.2f: table against direct, largest relative difference %.3g\n", b, worst);
    EXPECT_LE(worst, 1e-6) << "bias " << b;
  }
}

TEST(Drago, RangesATableCannotCoverAreEvaluatedDirectly) {
  // Denormal luminances (segments of the float bits are no longer relatively narrow there) and
  // ranges beyond 128 stops fall back to eq. 4 at every pixel, and still match it.
  for (const Image& in : {ramp(64, -140.0, 20.0), ramp(64, -60.0, 140.0)}) {
    const ToneMapped tm = drago(in);
    EXPECT_EQ(std::get<std::string>(tm.parameters.at("drago:evaluation")), "direct");
    for (float v : tm.image.pixels) EXPECT_TRUE(std::isfinite(v));
  }
  const Image in = ramp(64, -60.0, 140.0);
  testing::expect_close(drago(in).image, reference_drago(in, 20.0 / 61, 40.0 / 61, 1.0 / 61, 0.85, 100, 1),
                        kDragoTolerance);
}

TEST(Drago, OutputLuminanceWithinZeroOneAndMonotonic) {
  Image ramp = Image::rgb(300, 1);
  for (int x = 0; x < 300; ++x) {
    const float v = float(std::exp2(-12 + 0.1 * x));
    ramp.at(x, 0, 0) = v, ramp.at(x, 0, 1) = 0.9f * v, ramp.at(x, 0, 2) = 0.7f * v;
  }
  const ToneMapped tm = drago(ramp);
  double previous = -1;
  for (int x = 0; x < 300; ++x) {
    const float* q = tm.image.pixel(x, 0);
    const double ld = (20.0 * q[0] + 40.0 * q[1] + q[2]) / 61.0;
    EXPECT_GE(ld, previous) << x;
    EXPECT_LE(ld, 1.0 + 1e-6) << x;  // Ld_max = 100 maps Lwmax to exactly 1
    previous = ld;
  }
  EXPECT_NEAR(previous, 1.0, 1e-5);
}

TEST(Drago, DegenerateImagesGiveFiniteOutputs) {
  std::vector<Image> images = {Image::rgb(1, 1), Image::rgb(9, 1), Image::rgb(1, 9), Image::rgb(4, 4)};
  images[0].pixels = {1e-4f, 2e-4f, 3e-4f};
  for (std::size_t i = 0; i < images[1].pixels.size(); ++i) images[1].pixels[i] = float(i * i);
  for (std::size_t i = 0; i < images[2].pixels.size(); ++i) images[2].pixels[i] = 1e3f * float(i);
  std::fill(images[3].pixels.begin(), images[3].pixels.end(), 7.0f);  // constant
  images.push_back(Image::rgb(3, 3));                                   // all black
  for (const Image& in : images) {
    const ToneMapped tm = drago(in);
    for (float v : tm.image.pixels) EXPECT_TRUE(std::isfinite(v)) << in.width << "x" << in.height;
  }
  for (float v : drago(Image::rgb(3, 3)).image.pixels) EXPECT_EQ(v, 0.0f);
}

TEST(Drago, RejectsBadParameters) {
  for (double b : {0.0, -0.5, 1.5}) {
    DragoParams p;
    p.bias = b;
    EXPECT_THROW(drago(hand_built(), p), UserError);
  }
  DragoParams p;
  p.ld_max = 0;
  EXPECT_THROW(drago(hand_built(), p), UserError);
  p = {};
  p.exposure = -1;
  EXPECT_THROW(drago(hand_built(), p), UserError);
}

}  // namespace
}  // namespace darkroom
