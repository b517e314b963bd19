// What the denoiser must do, on synthetic renders whose truth is known (denoise_fixtures.h):
// reduce noise where the image is flat, keep edges the features show, leave a converged image
// alone, keep fireflies and bad pixels where they are, not blur what the features cannot explain
// (a mirror, glass) beyond what the halves justify, and give the same bits for any thread count.
// Small images and reduced windows keep the default run short; tools/chart_denoise.sh measures
// rendered scenes.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>

#include "renderer/denoise/denoise.h"
#include "tests/denoise/denoise_fixtures.h"

namespace darkroom::denoise {
namespace {

using darkroom::testing::Surface;
using darkroom::testing::SyntheticRender;

DenoiseOutput run(const std::vector<MergePart>& parts, const DenoiseParams& params) {
  const DenoiseInput input =
      prepare_denoise_input(parts, InputOptions{}, [](const std::string&) {});
  return denoise(input, params);
}
DenoiseOutput run(const std::vector<MergePart>& parts) {
  static const DenoiseParams defaults;
  return run(parts, defaults);
}

// Mean squared difference from `truth` over the pixels [x0, x1) x [y0, y1), channel G.
double mse(const Image& image, const Image& truth, int x0, int y0, int x1, int y1) {
  const int g = image.channel_index("G");
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) sum += std::pow(image.at(x, y, g) - truth.at(x, y, 1), 2);
  return sum / double((x1 - x0) * (y1 - y0));
}

// relMSE (docs/denoise.md) over the same pixels: (x - truth)^2 / (truth^2 + 0.01), channel G.
double relmse(const Image& image, const Image& truth, int x0, int y0, int x1, int y1) {
  const int g = image.channel_index("G");
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      sum += std::pow(image.at(x, y, g) - truth.at(x, y, 1), 2) /
             (std::pow(truth.at(x, y, 1), 2) + 0.01);
  return sum / double((x1 - x0) * (y1 - y0));
}

Image merged_raw(const std::vector<MergePart>& parts) { return merge_parts(parts, {}).image; }

TEST(Denoise, FlatWallNoiseFallsTenfoldAt16Samples) {
  SyntheticRender render{darkroom::testing::flat_wall(0.5f), 48, 48};
  const std::vector<MergePart> parts = render.parts(16, 4);
  const Image truth = render.truth();
  const double raw = mse(merged_raw(parts), truth, 0, 0, 48, 48);
  // Exponential samples: relative sigma 1/sqrt(16) = 0.25, mse 0.0156 at 0.5.
  EXPECT_NEAR(raw, 0.25 * 0.25 * 0.25, 0.004);
  // The default estimate (the halves) and the moments (honest for these independent samples).
  for (const VarianceEstimate estimate : {VarianceEstimate::Halves, VarianceEstimate::Moments}) {
    DenoiseParams params;
    params.variance = estimate;
    const double denoised = mse(run(parts, params).image, truth, 0, 0, 48, 48);
    EXPECT_LT(denoised, raw / 10) << "raw " << raw << " denoised " << denoised;
  }
}

TEST(Denoise, CheckerboardEdgesStaySharp) {
  // Albedo squares of 8 pixels; the features show every edge. Contrast across each vertical
  // edge (the pixels either side of it) against the truth's.
  SyntheticRender render{darkroom::testing::checkerboard(8), 48, 48};
  const std::vector<MergePart> parts = render.parts(16, 4);
  const Image truth = render.truth();
  const DenoiseOutput out = run(parts);
  const int g = out.image.channel_index("G");
  double contrast = 0, truth_contrast = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 8; x < 48; x += 8) {
      contrast += std::abs(out.image.at(x, y, g) - out.image.at(x - 1, y, g));
      truth_contrast += std::abs(truth.at(x, y, 1) - truth.at(x - 1, y, 1));
    }
  EXPECT_NEAR(contrast / truth_contrast, 1.0, 0.05);
  EXPECT_LT(mse(out.image, truth, 0, 0, 48, 48), mse(merged_raw(parts), truth, 0, 0, 48, 48) / 5);
}

TEST(Denoise, ConvergedInputBarelyChanges) {
  // 4096 samples: the output differs from the input by less than one standard error on average.
  SyntheticRender render{darkroom::testing::checkerboard(6, 0.2f, 0.9f), 24, 24};
  const std::vector<MergePart> parts = render.parts(4096, 2);
  const Image raw = merged_raw(parts);
  const DenoiseOutput out = run(parts);
  const int g = raw.channel_index("G"), se = raw.channel_index(kStderrChannels[1]);
  double mean_z = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x)
      mean_z += std::abs(out.image.at(x, y, 1) - raw.at(x, y, g)) / raw.at(x, y, se);
  mean_z /= 24 * 24;
  EXPECT_LT(mean_z, 1.0);
}

TEST(Denoise, LoneFireflyStaysInItsPixel) {
  SyntheticRender render{darkroom::testing::flat_wall(0.5f), 40, 40};
  std::vector<MergePart> parts = render.parts(16, 4);
  const DenoiseOutput clean = run(parts);
  // One sample of 1000 times the mean in part 1 at (20, 20): the part's mean there rises by
  // 1000 * 0.5 / 4.
  float* px = parts[1].image.pixel(20, 20);
  for (int c = 0; c < 3; ++c) {
    px[c] += 1000 * 0.5f / 4;
    px[3 + c] += 1000 * 1000 * 0.25f / 4;
  }
  const DenoiseOutput fire = run(parts);
  EXPECT_EQ(fire.report.outliers, 1);
  double worst = 0;
  for (int y = 0; y < 40; ++y)
    for (int x = 0; x < 40; ++x)
      if (x != 20 || y != 20)
        worst = std::max(worst, double(std::abs(fire.image.at(x, y, 1) - clean.image.at(x, y, 1))));
  // The firefly's half now holds the other half's value there, which moves its neighbours a
  // little (~1e-3); spreading the spike (31 over the merged mean) would move them by ~0.3.
  EXPECT_LT(worst, 0.01);
  // The pixel keeps its half's share of the spike: 1000 * 0.5 / 16 over the merged mean.
  EXPECT_NEAR(fire.image.at(20, 20, 1) - clean.image.at(20, 20, 1), 1000 * 0.5 / 16, 1.0);
}

TEST(Denoise, ASparseHighlightIsNotMadeWorse) {
  // A small light's glossy reflection at 4 samples: a 3 x 3 highlight of 500 times the dim wall
  // around it, which each of its pixels' samples finds once in four, the others seeing nothing.
  // Every highlight pixel is a spike in one half, among neighbours as noisy, so the outlier test
  // (10 standard errors of the neighbourhood) keeps them in the filters.
  SyntheticRender render{darkroom::testing::flat_wall(0.05f), 40, 40};
  std::vector<MergePart> parts = render.parts(4, 4);  // one sample per part
  Image truth = render.truth();
  const float level = 4 * 500 * 0.05f;  // the sample that finds the light
  for (int y = 19; y < 22; ++y)
    for (int x = 19; x < 22; ++x)
      for (int i = 0; i < 4; ++i) {
        float* px = parts[i].image.pixel(x, y);
        const float v = i == (x + 2 * y) % 4 ? level : 0.0f;
        for (int c = 0; c < 3; ++c) {
          px[c] = v;
          px[3 + c] = v * v;
          truth.at(x, y, c) = level / 4;
        }
      }
  const Image raw = merged_raw(parts);
  // The highlight and the wall around it, where a smear would land, against the truth in
  // relMSE, which a highlight spread over dim pixels raises by far more than a dimmed highlight.
  // The raw merge's error is the wall's noise alone: the denoised one must be below it, with
  // the bound of the output near the raw pixel and without it.
  const double raw_error = relmse(raw, truth, 8, 8, 32, 32);
  const double error = relmse(run(parts).image, truth, 8, 8, 32, 32);
  EXPECT_LT(error, raw_error) << "raw " << raw_error << " denoised " << error;
  DenoiseParams unbounded;
  unbounded.nfor.raw_bound.sigmas = 0;
  const double unbounded_error = relmse(run(parts, unbounded).image, truth, 8, 8, 32, 32);
  EXPECT_LT(unbounded_error, raw_error) << "raw " << raw_error << " denoised " << unbounded_error;
  // The errors pooled as they are (NFOR's 5.3): the highlight's variance, spread by the error
  // filter, makes the raw candidate lose all around it, and a blur wins.
  DenoiseParams pooled = unbounded;
  pooled.nfor.scaled_errors = false;
  const double smeared = relmse(run(parts, pooled).image, truth, 8, 8, 32, 32);
  EXPECT_GT(smeared, 50 * raw_error) << "the case no longer exercises the error scale";
  std::printf("[ measured ] relMSE around the highlight: raw %.4g, denoised %.4g, unbounded %.4g, "
              "errors pooled unscaled %.4g\n",
              raw_error, error, unbounded_error, smeared);
}

TEST(Denoise, BadPixelsAreNotSpread) {
  SyntheticRender render{darkroom::testing::flat_wall(0.5f), 32, 32};
  std::vector<MergePart> parts = render.parts(16, 4);
  const DenoiseOutput clean = run(parts);
  // A NaN in one part (the merge leaves that part out there), a negative pixel in another.
  parts[0].image.at(10, 10, 0) = std::nanf("");
  for (int c = 0; c < 3; ++c) parts[3].image.at(20, 5, c) = -50.0f;
  const DenoiseOutput bad = run(parts);
  EXPECT_EQ(bad.report.nonfinite_pixels, 1);
  EXPECT_EQ(bad.report.negative_pixels, 1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      if ((x == 10 && y == 10) || (x == 20 && y == 5)) continue;
      for (int c = 0; c < 3; ++c) {
        ASSERT_TRUE(std::isfinite(bad.image.at(x, y, c)));
        // Each bad pixel's data did change (fewer samples there, another half's value), which
        // moves its neighbours a little; spreading -50 would move them by ~0.5.
        EXPECT_NEAR(bad.image.at(x, y, c), clean.image.at(x, y, c), 0.02) << x << "," << y;
      }
    }
  for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(bad.image.at(10, 10, c)));
}

TEST(Denoise, MirrorDetailTheFeaturesMissIsNotBlurredBeyondTheNoise) {
  // The right half is a mirror: flat albedo and normal, but it shows a fine reflected stripe
  // pattern (2-pixel stripes of 0.2 and 0.6) that no feature explains. The denoised error there
  // must not exceed the raw error: the halves show the stripes are real.
  auto mirror = [](double x, double y) {
    if (x < 24) return Surface{{0.4f, 0.4f, 0.4f}, {0.5f, 0.5f, 0.5f}, {0, 0, 1}};
    const float v = int(std::floor(x / 2)) % 2 ? 0.6f : 0.2f;
    return Surface{{v, v, v}, {0.9f, 0.9f, 0.9f}, {0, 0, 1}};
  };
  SyntheticRender render{mirror, 48, 32};
  const std::vector<MergePart> parts = render.parts(64, 4);
  const Image truth = render.truth();
  const DenoiseOutput out = run(parts);
  const double raw = mse(merged_raw(parts), truth, 26, 0, 48, 32);
  const double denoised = mse(out.image, truth, 26, 0, 48, 32);
  EXPECT_LE(denoised, raw) << "raw " << raw << " denoised " << denoised;
  // ... while the flat diffuse half is still denoised.
  EXPECT_LT(mse(out.image, truth, 0, 0, 22, 32), mse(merged_raw(parts), truth, 0, 0, 22, 32) / 5);
}

TEST(Denoise, GlassDetailTheFeaturesMissIsNotBlurredBeyondTheNoise) {
  // A glass pane over the middle: render's AOVs there are the pane's (albedo 1, one normal), the
  // colour is a checkerboard seen through it, shrunk to 3-pixel squares and dimmed, at 16
  // samples (noisier than the mirror's 64). Where the halves show the squares are real, the
  // denoised error must not exceed the raw error.
  auto glass = [](double x, double y) {
    if (x < 16 || x >= 40) return Surface{{0.5f, 0.5f, 0.5f}, {0.6f, 0.6f, 0.6f}, {0, 0, 1}};
    const bool odd = (int(std::floor(x / 3)) + int(std::floor(y / 3))) % 2 != 0;
    const float v = odd ? 0.7f : 0.1f;
    return Surface{{v, v, v}, {1, 1, 1}, {0.2f, 0, 0.98f}};
  };
  SyntheticRender render{glass, 56, 36};
  const std::vector<MergePart> parts = render.parts(16, 4);
  const Image truth = render.truth();
  const DenoiseOutput out = run(parts);
  const double raw = mse(merged_raw(parts), truth, 18, 0, 38, 36);
  const double denoised = mse(out.image, truth, 18, 0, 38, 36);
  EXPECT_LE(denoised, raw) << "raw " << raw << " denoised " << denoised;
  EXPECT_LT(mse(out.image, truth, 0, 0, 14, 36), mse(merged_raw(parts), truth, 0, 0, 14, 36) / 5);
}

TEST(Denoise, WithoutFeaturesItStillRunsAndSaysSo) {
  SyntheticRender render{darkroom::testing::flat_wall(0.5f), 24, 24};
  render.aovs = false;
  const DenoiseOutput out = run(render.parts(16, 2));
  EXPECT_TRUE(out.report.features_used.empty());
  EXPECT_EQ(out.report.features_missing, (std::vector<std::string>{"albedo", "normal"}));
  EXPECT_NE(std::get<std::string>(out.image.attributes.at(kDenoiseParamsAttribute)).find("features none"),
            std::string::npos);
}

TEST(Denoise, ExactPathAgreesWithTheFastOne) {
  SyntheticRender render{darkroom::testing::checkerboard(5), 20, 18};
  const std::vector<MergePart> parts = render.parts(16, 2);
  DenoiseParams params;
  params.nfor.regression.window_radius = 4;
  params.nfor.error_filter.window_radius = 4;
  params.nfor.feature_filter.window_radius = 3;
  const DenoiseOutput fast = run(parts, params);
  params.nfor.exact = true;
  const DenoiseOutput exact = run(parts, params);
  double worst = 0;
  for (std::size_t i = 0; i < fast.image.pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(fast.image.pixels[i] - exact.image.pixels[i])));
  // Values up to 0.8; the selection's one-hot choice may flip where two errors tie within
  // float rounding, which the error filter then spreads thinly.
  EXPECT_LT(worst, 1e-3);
}

TEST(Denoise, SameBitsForAnyThreadCount) {
  SyntheticRender render{darkroom::testing::checkerboard(7), 50, 34};
  const std::vector<MergePart> parts = render.parts(8, 2);
  DenoiseOutput one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = run(parts);
  }
  const DenoiseOutput many = run(parts);
  EXPECT_EQ(one.image.pixels.size(), many.image.pixels.size());
  EXPECT_TRUE(std::equal(one.image.pixels.begin(), one.image.pixels.end(), many.image.pixels.begin()));
}

}  // namespace
}  // namespace darkroom::denoise
