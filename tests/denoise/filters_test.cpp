// The fast filters against their double-precision references, and their determinism.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "renderer/denoise/nl_means.h"
#include "renderer/denoise/regression.h"

namespace darkroom::denoise {
namespace {

// A noisy image with structure: smooth ramps, a sharp step and per-pixel noise, so that weights
// are neither all 1 nor all 0.
struct Inputs {
  Buffer colour, guide, variance, features, usable;
  Inputs(int w, int h, int features_count, std::uint64_t seed)
      : colour(w, h, 3), guide(w, h, 3), variance(w, h, 3), features(w, h, features_count),
        usable(w, h, 1, 1.0f) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const float step = x > w / 2 ? 1.0f : 0.2f;
        for (int c = 0; c < 3; ++c) {
          const float truth = step * (0.5f + 0.3f * c) + 0.01f * y;
          const float sigma = 0.05f * (1 + c);
          colour.at(x, y, c) = truth + sigma * n(rng);
          guide.at(x, y, c) = truth + sigma * n(rng);
          variance.at(x, y, c) = sigma * sigma;
        }
        for (int j = 0; j < features_count; ++j)
          features.at(x, y, j) = (j % 2 ? step : 0.02f * x) + 0.01f * n(rng);
      }
  }
};

double max_difference(const Buffer& a, const Buffer& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.values.size(); ++i)
    worst = std::max(worst, double(std::abs(a.values[i] - b.values[i])));
  return worst;
}

TEST(NlMeans, FastMatchesTheReference) {
  // Odd sizes: partial tiles on both axes; radii that reach past the borders.
  Inputs in(45, 37, 2, 3);
  in.usable.at(10, 10, 0) = 0.0f;  // a pixel nobody may use
  const std::vector<const Buffer*> images{&in.colour, &in.variance};
  std::vector<Buffer> fast;
  for (int group : {1, 3}) {
    SCOPED_TRACE(group);
    NlMeansParams params{4, 2, 0.7f, group};
    fast = nl_means(images, in.guide, in.variance, params, &in.usable);
    const std::vector<Buffer> exact =
        nl_means_exact(images, in.guide, in.variance, params, &in.usable);
    // Float distances and fast::exp2 (3e-7) against double: well under the noise (0.05).
    EXPECT_LT(max_difference(fast[0], exact[0]), 2e-5);
    EXPECT_LT(max_difference(fast[1], exact[1]), 2e-6);
    EXPECT_EQ(fast[0].at(10, 10, 1), in.colour.at(10, 10, 1));  // kept as it was
  }
  // It filtered: the output is nearer the per-pixel truth than the input (noise 0.05-0.15).
  double before = 0, after = 0;
  for (int y = 0; y < 37; ++y)
    for (int x = 5; x < 40; ++x) {
      if (x >= 20 && x <= 25) continue;  // the step
      const float truth = (x > 22 ? 1.0f : 0.2f) * 0.5f + 0.01f * y;
      before += std::pow(in.colour.at(x, y, 0) - truth, 2);
      after += std::pow(fast[0].at(x, y, 0) - truth, 2);
    }
  EXPECT_LT(after, 0.3 * before);
}

TEST(Regression, FastMatchesTheReference) {
  for (int features : {0, 3, 6}) {
    SCOPED_TRACE(features);
    Inputs in(35, 29, features, 5 + features);
    in.usable.at(3, 4, 0) = 0.0f;
    RegressionParams params;
    params.window_radius = 4;
    params.patch_radius = 2;
    params.bandwidths = {0.5f, 1.0f};
    const RegressionInput input{in.colour, in.guide, in.variance, in.features, &in.usable};
    const std::vector<Buffer> fast = collaborative_regression(input, params);
    const std::vector<Buffer> exact = collaborative_regression_exact(input, params);
    ASSERT_EQ(fast.size(), 2u);
    for (int b = 0; b < 2; ++b) {
      // Normal equations in float with the ridge's conditioning (~1e3): 1e-4 of values ~1.
      EXPECT_LT(max_difference(fast[b], exact[b]), 2e-4) << "bandwidth " << b;
      EXPECT_EQ(fast[b].at(3, 4, 2), in.colour.at(3, 4, 2));
    }
  }
}

TEST(Regression, ReproducesAnAffineImageExactly) {
  // Colour an affine function of position and features: every fit is exact, whatever the
  // weights, so the output is the truth (up to the ridge's pull, tiny at 1e-7).
  const int w = 40, h = 33;
  Buffer colour(w, h, 3), features(w, h, 2), variance(w, h, 3, 0.01f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      features.at(x, y, 0) = (x * 7 + y * 3) % 11 / 11.0f;
      features.at(x, y, 1) = y > 15 ? 1.0f : 0.0f;
      for (int c = 0; c < 3; ++c)
        colour.at(x, y, c) = 0.3f + 0.01f * x - 0.02f * y * c + 0.5f * features.at(x, y, 0) +
                             0.2f * c * features.at(x, y, 1);
    }
  RegressionParams params;
  params.window_radius = 5;
  params.ridge = 1e-7f;
  const std::vector<Buffer> out =
      collaborative_regression({colour, colour, variance, features, nullptr}, params);
  for (const Buffer& b : out) EXPECT_LT(max_difference(b, colour), 2e-4);
}

TEST(Filters, SameBitsForAnyThreadCount) {
  Inputs in(70, 51, 6, 9);
  RegressionParams params;
  params.window_radius = 5;
  const RegressionInput input{in.colour, in.guide, in.variance, in.features, nullptr};
  std::vector<Buffer> one, many;
  std::vector<Buffer> nl_one, nl_many;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = collaborative_regression(input, params);
    nl_one = nl_means({&in.colour}, in.guide, in.variance, {5, 3, 0.5f});
  }
  many = collaborative_regression(input, params);
  nl_many = nl_means({&in.colour}, in.guide, in.variance, {5, 3, 0.5f});
  for (std::size_t b = 0; b < one.size(); ++b) EXPECT_EQ(one[b].values, many[b].values);
  EXPECT_EQ(nl_one[0].values, nl_many[0].values);
}

TEST(Filters, ImagesSmallerThanTheWindow) {
  // 3 x 2 pixels under a 19 x 19 window and 7 x 7 patches: no crash, finite output, and
  // the references agree.
  Inputs in(3, 2, 6, 1);
  RegressionParams params;
  const RegressionInput input{in.colour, in.guide, in.variance, in.features, nullptr};
  const std::vector<Buffer> fast = collaborative_regression(input, params);
  const std::vector<Buffer> exact = collaborative_regression_exact(input, params);
  for (float v : fast[0].values) EXPECT_TRUE(std::isfinite(v));
  EXPECT_LT(max_difference(fast[0], exact[0]), 2e-4);
  const std::vector<Buffer> nl = nl_means({&in.colour}, in.guide, in.variance, {5, 3, 0.5f});
  const std::vector<Buffer> nl_exact =
      nl_means_exact({&in.colour}, in.guide, in.variance, {5, 3, 0.5f});
  EXPECT_LT(max_difference(nl[0], nl_exact[0]), 2e-5);
}

}  // namespace
}  // namespace darkroom::denoise
