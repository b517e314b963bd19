// The report's experiment: multiplying an input by 10, 100, 1000 (or 0.001) must change the 8-bit
// sRGB output by at most one code value per channel, for every operator on its fast and its exact
// path. The operators normalise by statistics of the image (log-average, Lwhite, percentiles,
// Lwmax, the base range), so they are scale-invariant in exact arithmetic as long as every such
// statistic scales with the image — black pixels included, which the paper's absolute δ breaks
// (luminance.h). Float rounding at a code boundary allows the one code.
// The same check runs on photographs (pipeline_test.cpp) and on a render (renderer tests).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/tonemap/scale_check.h"
#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

using testing::every_operator_path;
using testing::kRadianceFactors;
using testing::OperatorPath;

// `image` with a fraction of its pixels set to exact black, chosen at random (a fixed seed).
Image with_black_pixels(Image image, double fraction, std::uint32_t seed = 11) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution black(fraction);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (black(rng)) std::fill_n(image.pixel(x, y), 3, 0.0f);
  return image;
}

// 24 stops (2^-8 … 2^16, plus noise), colour everywhere.
Image wide_range() { return testing::synthetic_hdr(512, 64, -8.0, 24.0); }

TEST(ScaleConsistency, NoBlackPixels) {
  for (const OperatorPath& path : every_operator_path())
    testing::expect_scale_invariant(wide_range(), path, 150);
}

TEST(ScaleConsistency, HalfThePixelsBlack) {
  const Image input = with_black_pixels(wide_range(), 0.5);
  for (const OperatorPath& path : every_operator_path()) testing::expect_scale_invariant(input, path, 150);
}

TEST(ScaleConsistency, BlackBackgroundAroundAnObject) {
  // A render's empty background: a lit block in the middle, black all around (84% of pixels).
  Image input = Image::rgb(256, 96);
  const Image object = testing::synthetic_hdr(96, 40, -4.0, 16.0);
  for (int y = 0; y < object.height; ++y)
    for (int x = 0; x < object.width; ++x) std::copy_n(object.pixel(x, y), 3, input.pixel(x + 80, y + 28));
  for (const OperatorPath& path : every_operator_path()) testing::expect_scale_invariant(input, path, 150);
}

TEST(ScaleConsistency, VeryDarkImages) {
  // Luminances 2^-32 … 2^-20 (2e-10 … 1e-6): at or below the paper's δ = 1e-6, where log(δ + Lw)
  // is mostly log δ. The default leaves δ out; the check covers the dimmer ×0.001 too (2^-42).
  const Image dark = testing::synthetic_hdr(256, 32, -32.0, 12.0);
  for (const OperatorPath& path : every_operator_path()) testing::expect_scale_invariant(dark, path, 150);
}

// The paper's absolute δ stays available (--delta 1e-6) and is documented as not scale-invariant:
// this shows the failure the default removes, so the check above cannot pass by accident.
TEST(ScaleConsistency, PapersAbsoluteDeltaIsNotScaleInvariantWithBlackPixels) {
  const Image input = with_black_pixels(wide_range(), 0.5);
  for (ToneOperator op : {ToneOperator::reinhard, ToneOperator::reinhard_local, ToneOperator::drago}) {
    const OperatorPath path{op, false};
    const testing::ScaleChange paper = testing::scale_change(input, path, kPaperLogAverageDelta);
    EXPECT_GT(paper.worst(), 1) << path.name() << " with the paper's delta";
    EXPECT_LE(testing::scale_change(input, path).worst(), 1) << path.name();
  }
  const testing::ScaleChange dark =
      testing::scale_change(testing::synthetic_hdr(256, 32, -32.0, 12.0), {ToneOperator::reinhard, false},
                            kPaperLogAverageDelta);
  EXPECT_GT(dark.worst(), 1) << "reinhard with the paper's delta on a very dark image";
}

// Every statistic an operator takes from the image scales with it: those in luminance units by k,
// the log10 base range of durand by log10 k, the dimensionless ones not at all.
TEST(ScaleConsistency, EveryStatisticScalesWithTheImage) {
  const Image input = with_black_pixels(wide_range(), 0.3);
  const double k = 1000.0;
  const Image brighter = testing::scaled(input, float(k));
  struct Statistic {
    ToneOperator op;
    bool automatic;
    const char* key;
    enum { times_k, plus_log10_k, unchanged } rule;
  };
  const Statistic statistics[] = {
      {ToneOperator::reinhard, false, "reinhard:logAverage", Statistic::times_k},
      {ToneOperator::reinhard, false, "reinhard:Lmax", Statistic::times_k},
      {ToneOperator::reinhard, false, "reinhard:Lwhite", Statistic::unchanged},
      {ToneOperator::reinhard, true, "reinhard:key", Statistic::unchanged},
      {ToneOperator::reinhard, true, "reinhard:Lwhite", Statistic::unchanged},
      {ToneOperator::reinhard, true, "reinhard:Lmin", Statistic::times_k},
      {ToneOperator::reinhard, true, "reinhard:LmaxRobust", Statistic::times_k},
      {ToneOperator::reinhard_local, false, "reinhard-local:logAverage", Statistic::times_k},
      {ToneOperator::drago, false, "drago:logAverage", Statistic::times_k},
      {ToneOperator::drago, false, "drago:Lwmax", Statistic::times_k},
      {ToneOperator::durand, false, "durand:baseMin", Statistic::plus_log10_k},
      {ToneOperator::durand, false, "durand:baseMax", Statistic::plus_log10_k},
      {ToneOperator::durand, false, "durand:gamma", Statistic::unchanged},
  };
  for (const Statistic& s : statistics) {
    const testing::OperatorPath path{s.op, false, s.automatic};
    Image a = input, b = brighter;
    const double x = std::get<double>(apply_operator(s.op, a, testing::settings_for(path)).at(s.key));
    const double y = std::get<double>(apply_operator(s.op, b, testing::settings_for(path)).at(s.key));
    const double want = s.rule == Statistic::times_k ? k * x : s.rule == Statistic::plus_log10_k ? x + std::log10(k) : x;
    EXPECT_NEAR(y, want, 2e-6 * std::max(1.0, std::abs(want))) << path.name() << " " << s.key;
  }
}

}  // namespace
}  // namespace darkroom
