// TMQI (tonemap/tmqi.h): closed forms, invariance to the HDR's scale, refusals. The agreement with
// the authors' reference implementation is checked by tools/verify_tmqi.sh, not here.
#include "tonemap/tmqi.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/error.h"
#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

// A grey picture of 8-bit codes, as read_image returns an 8-bit file (code / 255).
Image grey_picture(int width, int height, auto&& code_at) {
  Image picture = Image::rgb(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float v = float(code_at(x, y)) / 255.0f;
      float* p = picture.pixel(x, y);
      p[0] = p[1] = p[2] = v;
    }
  return picture;
}

// Grey HDR noise: every 11 x 11 window at every scale has a standard deviation far above the
// visibility thresholds once stretched to [0, 2^32 - 1].
Image textured_hdr(int width, int height, std::uint32_t seed = 5) {
  Image hdr = Image::rgb(width, height);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> level(1.0f, 100.0f);
  for (std::size_t i = 0; i < hdr.pixel_count(); ++i) hdr.pixels[3 * i] = hdr.pixels[3 * i + 1] = hdr.pixels[3 * i + 2] = level(rng);
  return hdr;
}

double standard_normal_cdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

// The paper's constants, written out again here so that the test does not read the library's.
constexpr double kA = 0.8012, kAlpha = 0.3046, kBeta = 0.7088;
constexpr double kWeightSum = 0.0448 + 0.2856 + 0.3001 + 0.2363 + 0.1333;

// Sect. II-B for a picture of one code value v: the brightness term, and the contrast term from
// the blocks' standard deviations, each block of k pixels padded with 121 - k zeros:
// std = v sqrt(k (121 - k) / (121 * 120)).
double flat_naturalness(int width, int height, double v) {
  double weighted = 0;
  for (int y0 = 0; y0 < height; y0 += 11)
    for (int x0 = 0; x0 < width; x0 += 11) {
      const double k = double(std::min(11, width - x0) * std::min(11, height - y0));
      weighted += k * v * std::sqrt(k * (121 - k) / (121.0 * 120.0));
    }
  const double contrast = weighted / (double(width) * height);
  const double brightness = std::exp(-std::pow(v - 115.94, 2) / (2 * 27.99 * 27.99));
  const double t = contrast / 64.29, mode = 3.4 / 12.5;
  const double beta = t > 0 ? std::pow(t / mode, 3.4) * std::pow((1 - t) / (1 - mode), 9.1) : 0.0;
  return brightness * beta;
}

// A flat picture over a textured scene: every window has sigma_hdr >> threshold (visible: 1) and
// sigma_ldr = 0 (Phi(-3)), sigma_xy = 0, so every local fidelity, every scale's mean, is
// (2 Phi(-3) + C1) / (1 + Phi(-3)^2 + C1), and S is that to the power of the weights' sum.
TEST(Tmqi, FlatPictureOverTexturedSceneHasItsClosedForm) {
  const double p = standard_normal_cdf(-3.0);
  const double local = (2 * p + 0.01) / (1 + p * p + 0.01);
  const double s = std::pow(local, kWeightSum);
  for (const auto& [width, height, code] : {std::tuple{176, 176, 128}, std::tuple{170, 181, 90}}) {
    SCOPED_TRACE(::testing::Message() << width << "x" << height << " code " << code);
    const TmqiScore score = tmqi(textured_hdr(width, height), grey_picture(width, height, [&](int, int) { return code; }));
    for (double scale : score.scales) EXPECT_NEAR(scale, local, 1e-9);
    EXPECT_NEAR(score.s, s, 1e-9);
    // 176 = 16 * 11: whole blocks only, no contrast, N = 0. 170 x 181: the zero-padded edge
    // blocks give the contrast.
    const double n = flat_naturalness(width, height, code);
    EXPECT_NEAR(score.n, n, 1e-9);
    if (width == 176) {
      EXPECT_EQ(score.n, 0.0);
    }
    EXPECT_NEAR(score.q, kA * std::pow(s, kAlpha) + (1 - kA) * std::pow(n, kBeta), 1e-9);
  }
}

// A picture whose luminance is an affine function of the scene's: in every window the two are
// perfectly correlated and either both flat or both well above the thresholds, so S = 1. The
// pattern: 16-px squares of codes 0 and 255 (2-px squares at the fourth scale, still textured), the
// scene 0.01 and 100 under them.
TEST(Tmqi, PerfectlyCorrelatedPictureHasFullStructuralFidelity) {
  const int size = 256;
  auto code = [](int x, int y) { return ((x / 16 + y / 16) % 2) * 255; };
  const Image picture = grey_picture(size, size, code);
  Image hdr = Image::rgb(size, size);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float* p = hdr.pixel(x, y);
      p[0] = p[1] = p[2] = code(x, y) ? 100.0f : 0.01f;
    }
  const TmqiScore score = tmqi(hdr, picture);
  for (double scale : score.scales) EXPECT_NEAR(scale, 1.0, 1e-6);
  EXPECT_NEAR(score.s, 1.0, 1e-6);
  // Noise of +-20 codes breaks the correlation, and S drops 1000 times the tolerance above below 1.
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> noise(-20, 20);
  const Image noisy = grey_picture(size, size, [&](int x, int y) { return std::clamp(code(x, y) + noise(rng), 0, 255); });
  EXPECT_LT(tmqi(hdr, noisy).s, 1.0 - 1e-3);
}

// The HDR is stretched to [0, 2^32 - 1] first, so its scale cannot change the score (the
// reference's rounded stretch factor moves S by less than 1e-9 here).
TEST(Tmqi, InvariantToTheSceneScale) {
  const int width = 200, height = 170;
  const Image hdr = testing::synthetic_hdr(width, height, -6.0, 14.0);
  Image picture = Image::rgb(width, height);
  for (std::size_t i = 0; i < hdr.pixels.size(); ++i) {  // a log encoding of the scene, as codes
    const double v = std::clamp((std::log2(double(hdr.pixels[i])) + 7.0) / 16.0, 0.0, 1.0);
    picture.pixels[i] = float(std::round(v * 255.0) / 255.0);
  }
  const TmqiScore base = tmqi(hdr, picture);
  EXPECT_GT(base.s, 0.3);
  EXPECT_GT(base.n, 0.0);
  for (float factor : {1e-3f, 7.0f, 1e4f}) {
    SCOPED_TRACE(factor);
    Image scaled = hdr;
    for (float& v : scaled.pixels) v *= factor;
    const TmqiScore score = tmqi(scaled, picture);
    EXPECT_NEAR(score.q, base.q, 1e-9);
    EXPECT_NEAR(score.s, base.s, 1e-9);
    EXPECT_EQ(score.n, base.n);  // the picture alone decides N
  }
}

TEST(Tmqi, RefusesImagesTooSmallForFiveScales) {
  const int min = kTmqiMinSide;
  EXPECT_EQ(min, 161);  // ceil(161 / 16) = 11: one 11 x 11 window at the fifth scale
  for (const auto& [width, height] : {std::pair{min - 1, 400}, std::pair{400, min - 1}, std::pair{20, 20}}) {
    SCOPED_TRACE(::testing::Message() << width << "x" << height);
    EXPECT_THROW(tmqi_reference(textured_hdr(width, height)), UserError);
  }
  const Image hdr = textured_hdr(min, min);  // grey levels 1..100, shown as codes 2.5 x level
  const TmqiScore smallest = tmqi(hdr, grey_picture(min, min, [&](int x, int y) { return std::lround(2.5 * hdr.at(x, y, 0)); }));
  EXPECT_TRUE(std::isfinite(smallest.q));
  EXPECT_GT(smallest.s, 0.9);
}

TEST(Tmqi, RefusesMismatchedSizesAndNonFiniteScenes) {
  const Image hdr = textured_hdr(200, 180);
  EXPECT_THROW(tmqi(hdr, grey_picture(180, 200, [](int, int) { return 100; })), UserError);
  Image bad = hdr;
  bad.pixels[1234] = std::numeric_limits<float>::infinity();
  EXPECT_THROW(tmqi_reference(bad), UserError);
}

}  // namespace
}  // namespace darkroom
