// The merge's values: weighted mean over the union, associativity, standard error, non-finite
// exclusion, plain EXRs, gaps. All in memory, against sums the test computes itself.
#include "renderer/merge/merge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/renderer/merge/merge_fixtures.h"

namespace darkroom::testing {
namespace {

constexpr int kW = 9, kH = 7;

std::string attribute_string(const Image& image, const std::string& name) {
  auto it = image.attributes.find(name);
  if (it == image.attributes.end()) return "(absent)";
  const std::string* s = std::get_if<std::string>(&it->second);
  return s ? *s : "(not a string)";
}

bool has_warning(const MergeReport& report, const std::string& needle) {
  for (const std::string& w : report.warnings)
    if (w.find(needle) != std::string::npos) return true;
  return false;
}

TEST(Merge, WeightedMeanEqualsMeanOverUnion) {
  Samples s(kW, kH, 64, 1);
  // Unequal sizes: an unweighted average of the three means would be far off.
  std::vector<MergePart> parts{make_part(s, {"a.exr", 0, 3}), make_part(s, {"b.exr", 3, 20}),
                               make_part(s, {"c.exr", 20, 64})};
  MergeResult result = merge_parts(parts, {});
  const Image& out = result.image;
  ASSERT_EQ(out.width, kW);
  ASSERT_EQ(out.height, kH);
  const std::vector<SampleRange> all{{0, 64}};
  double worst = 0, unweighted_worst = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        int p = y * kW + x;
        worst = std::max(
            worst, relative_difference(out.at(x, y, out.channel_index(std::string(1, "RGB"[c]))),
                                       s.mean(p, c, all)));
        worst = std::max(worst,
                         relative_difference(out.at(x, y, out.channel_index(kMoment2Channels[c])),
                                             s.mean(p, c, all, true)));
        double unweighted =
            (parts[0].image.at(x, y, c) + parts[1].image.at(x, y, c) + parts[2].image.at(x, y, c)) /
            3.0;
        unweighted_worst =
            std::max(unweighted_worst, relative_difference(unweighted, s.mean(p, c, all)));
      }
  EXPECT_LE(worst, 1e-6);
  EXPECT_GT(unweighted_worst, 1e-2)
      << "the test data cannot tell a weighted from an unweighted mean";

  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(out.attributes, info));
  EXPECT_EQ(info.samples, 64);
  EXPECT_EQ(info.ranges, (std::vector<SampleRange>{{0, 64}}));
  EXPECT_EQ(info.scene_hash, "cafe0123");
  EXPECT_EQ(info.seed, 7u);
  EXPECT_EQ(info.max_depth, 5);
  EXPECT_DOUBLE_EQ(info.render_seconds, 4.5);
  EXPECT_EQ(attribute_string(out, kInputHashesAttribute), "cafe0123");
  EXPECT_EQ(out.channel_index(kSampleCountChannel), -1) << "every pixel holds all 64 samples";
  EXPECT_TRUE(result.report.warnings.empty()) << result.report.warnings.front();
}

TEST(Merge, IsAssociative) {
  Samples s(kW, kH, 40, 2);
  MergePart a = make_part(s, {"a.exr", 0, 5}), b = make_part(s, {"b.exr", 5, 17}),
            c = make_part(s, {"c.exr", 17, 40});
  Image all = merge_parts({a, b, c}, {}).image;
  Image ab = merge_parts({a, b}, {}).image;
  Image ab_c = merge_parts({as_part("ab.exr", ab), c}, {}).image;
  Image bc = merge_parts({b, c}, {}).image;
  Image a_bc = merge_parts({a, as_part("bc.exr", bc)}, {}).image;
  ASSERT_EQ(all.channel_names, ab_c.channel_names);
  ASSERT_EQ(all.channel_names, a_bc.channel_names);
  EXPECT_EQ(all.channel_index(kStderrChannels[0]), 6);
  // Means and moments are exact to float32 rounding; the standard error is derived from
  // E[x²] − E[x]², whose cancellation magnifies the rounding of the intermediate file.
  double worst = 0, worst_stderr = 0;
  for (std::size_t i = 0; i < all.pixels.size(); ++i) {
    double& w = is_derived_channel(all.channel_names[i % all.channels]) ? worst_stderr : worst;
    w = std::max(w, relative_difference(all.pixels[i], ab_c.pixels[i]));
    w = std::max(w, relative_difference(all.pixels[i], a_bc.pixels[i]));
  }
  EXPECT_LE(worst, 1e-6);
  EXPECT_LE(worst_stderr, 1e-4);
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(ab_c.attributes, info));
  EXPECT_EQ(info.samples, 40);
  EXPECT_EQ(info.ranges, (std::vector<SampleRange>{{0, 40}}));
}

TEST(Merge, StandardErrorMatchesSampleStandardError) {
  Samples s(kW, kH, 50, 3);
  MergeResult result =
      merge_parts({make_part(s, {"a.exr", 0, 11}), make_part(s, {"b.exr", 11, 50})}, {});
  const Image& out = result.image;
  ASSERT_TRUE(result.report.has_stderr);
  const std::vector<SampleRange> all{{0, 50}};
  double worst = 0;
  std::array<double, 3> mean{};
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        double expected = s.standard_error(y * kW + x, c, all);
        mean[c] += expected / (kW * kH);
        worst = std::max(worst, relative_difference(
                                    out.at(x, y, out.channel_index(kStderrChannels[c])), expected));
      }
  // The parts' moments are float32; E[x²] − E[x]² loses a few digits to cancellation.
  EXPECT_LE(worst, 1e-4);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(result.report.mean_stderr[c], mean[c], 1e-4 * mean[c]);
  EXPECT_EQ(result.report.pixels_without_stderr, 0);
}

TEST(Merge, OneSampleHasNoStandardError) {
  Samples s(kW, kH, 1, 4);
  MergeResult result = merge_parts({make_part(s, {"a.exr", 0, 1})}, {});
  EXPECT_FALSE(result.report.has_stderr);
  EXPECT_EQ(result.image.channel_index(kStderrChannels[0]), -1);
  EXPECT_TRUE(has_warning(result.report, "no standard error"));
}

TEST(Merge, NonFinitePixelsAreExcludedCountedAndStayExact) {
  Samples s(kW, kH, 30, 5);
  MergePart a = make_part(s, {"a.exr", 0, 10}), b = make_part(s, {"b.exr", 10, 20}),
            c = make_part(s, {"c.exr", 20, 30});
  b.image.at(2, 3, 1) = std::numeric_limits<float>::quiet_NaN();
  b.image.at(4, 0, 0) = std::numeric_limits<float>::infinity();
  c.image.at(2, 3, 4) = -std::numeric_limits<float>::infinity();  // in moment2.G only
  MergeResult result = merge_parts({a, b, c}, {});
  const Image& out = result.image;
  const MergeReport& report = result.report;
  EXPECT_EQ(report.parts[0].nonfinite_pixels, 0);
  EXPECT_EQ(report.parts[1].nonfinite_pixels, 2);
  EXPECT_EQ(report.parts[2].nonfinite_pixels, 1);
  EXPECT_EQ(report.nonfinite_pixels, 3);
  EXPECT_TRUE(has_warning(report, "b.exr: 2 pixels hold NaN or infinity"));
  EXPECT_TRUE(has_warning(report, "c.exr: 1 pixels hold NaN or infinity"));
  for (float v : out.pixels) ASSERT_TRUE(std::isfinite(v)) << "a NaN leaked into the merge";

  const int count = out.channel_index(kSampleCountChannel);
  ASSERT_GE(count, 0);
  EXPECT_EQ(out.at(2, 3, count), 10.0f);  // only a's samples are left at (2, 3)
  EXPECT_EQ(out.at(4, 0, count), 20.0f);
  EXPECT_EQ(out.at(0, 0, count), 30.0f);
  const std::vector<SampleRange> only_a{{0, 10}}, a_and_c{{0, 10}, {20, 30}};
  EXPECT_LE(relative_difference(out.at(2, 3, 0), s.mean(3 * kW + 2, 0, only_a)), 1e-6);
  EXPECT_LE(relative_difference(out.at(4, 0, 2), s.mean(4, 2, a_and_c)), 1e-6);
  EXPECT_LE(relative_difference(out.at(4, 0, out.channel_index(kStderrChannels[2])),
                                s.standard_error(4, 2, a_and_c)),
            1e-4);

  // The per-pixel counts keep a further merge exact where samples were missing.
  // d holds a's values relabelled as samples 30-40: the test knows them without a new draw.
  MergePart d = make_part(s, {"d.exr", 0, 10});
  d.image.attributes["darkroom:sampleRanges"] = std::string("30-40");
  d.header = read_part_header("d.exr", d.image);
  Image again = merge_parts({as_part("abc.exr", out), d}, {}).image;
  // At (2, 3): a's 10 samples and d's 10 (which repeat a's values): the mean of a, weighted 20.
  EXPECT_EQ(again.at(2, 3, again.channel_index(kSampleCountChannel)), 20.0f);
  EXPECT_LE(relative_difference(again.at(2, 3, 0), s.mean(3 * kW + 2, 0, only_a)), 1e-6);
  // At (4, 0): 20 samples of a and c plus d's 10 copies of a.
  double expected = (20 * s.mean(4, 2, a_and_c) + 10 * s.mean(4, 2, only_a)) / 30;
  EXPECT_LE(relative_difference(again.at(4, 0, 2), expected), 1e-6);
}

TEST(Merge, PixelWithoutAnyFiniteValueIsZeroWithCountZero) {
  Samples s(kW, kH, 4, 6);
  MergePart a = make_part(s, {"a.exr", 0, 2}), b = make_part(s, {"b.exr", 2, 4});
  a.image.at(1, 1, 0) = std::numeric_limits<float>::quiet_NaN();
  b.image.at(1, 1, 2) = std::numeric_limits<float>::quiet_NaN();
  MergeResult result = merge_parts({a, b}, {});
  EXPECT_EQ(result.report.pixels_without_samples, 1);
  EXPECT_EQ(result.image.at(1, 1, 0), 0.0f);
  EXPECT_EQ(result.image.at(1, 1, result.image.channel_index(kSampleCountChannel)), 0.0f);
  EXPECT_TRUE(has_warning(result.report, "1 pixels have no finite value"));
}

TEST(Merge, PlainExrsAreOneSampleEachWithAWarning) {
  Image a = Image::rgb(3, 2), b = Image::rgb(3, 2);
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    a.pixels[i] = float(i);
    b.pixels[i] = float(3 * i + 1);
  }
  MergeResult result = merge_parts(
      {MergePart{read_part_header("a.exr", a), a}, MergePart{read_part_header("b.exr", b), b}}, {});
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    EXPECT_FLOAT_EQ(result.image.pixels[i], float(2 * i + 0.5));
  EXPECT_TRUE(has_warning(result.report, "a.exr: no Darkroom attributes"));
  EXPECT_TRUE(has_warning(result.report, "b.exr: no Darkroom attributes"));
  EXPECT_FALSE(result.report.has_stderr);
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(result.image.attributes, info));
  EXPECT_EQ(info.samples, 2);
  // Re-readable: two unranged samples, consistent with darkroom:samples.
  EXPECT_EQ(read_part_header("ab.exr", result.image).unranged_samples, 2);
}

TEST(Merge, AllowedGapsAreAWarning) {
  Samples s(kW, kH, 30, 7);
  MergeResult result = merge_parts({make_part(s, {"a.exr", 0, 10}), make_part(s, {"c.exr", 20, 25}),
                                    make_part(s, {"b.exr", 10, 15})},
                                   {.allow_gaps = true});
  EXPECT_EQ(result.report.ranges, (std::vector<SampleRange>{{0, 15}, {20, 25}}));
  EXPECT_EQ(result.report.gaps, (std::vector<SampleRange>{{15, 20}}));
  EXPECT_TRUE(has_warning(result.report, "samples 15-20 are missing"));
  const std::vector<SampleRange> present{{0, 15}, {20, 25}};
  EXPECT_LE(relative_difference(result.image.at(3, 2, 1), s.mean(2 * kW + 3, 1, present)), 1e-6);
  EXPECT_EQ(attribute_string(result.image, "darkroom:sampleRanges"), "0-15,20-25");
}

TEST(Merge, KeepsOnlyTheAttributesEveryPartAgreesOn) {
  Samples s(kW, kH, 8, 9);
  MergePart a = make_part(s, {"a.exr", 0, 4}), b = make_part(s, {"b.exr", 4, 8});
  a.image.attributes["camera"] = std::string("left");
  b.image.attributes["camera"] = std::string("left");
  a.image.attributes["DateTime"] = std::string("2026:12:12 08:00:00");
  b.image.attributes["DateTime"] = std::string("2026:12:12 08:05:00");
  a.image.attributes["onlyA"] = 1;
  // A stale merge field in both inputs must not survive: the merge writes its own.
  a.image.attributes[kInputHashesAttribute] = std::string("stale");
  b.image.attributes[kInputHashesAttribute] = std::string("stale");
  Image out = merge_parts({a, b}, {}).image;
  EXPECT_EQ(attribute_string(out, "camera"), "left");
  EXPECT_EQ(attribute_string(out, "DateTime"), "(absent)");
  EXPECT_EQ(out.attributes.count("onlyA"), 0u);
  EXPECT_EQ(attribute_string(out, kInputHashesAttribute), "cafe0123");
  EXPECT_EQ(std::get<int>(out.attributes.at("darkroom:samples")), 8);
}

TEST(Merge, ChannelOrderOfPartsDoesNotMatter) {
  Samples s(kW, kH, 8, 8);
  MergePart a = make_part(s, {"a.exr", 0, 4}), b = make_part(s, {"b.exr", 4, 8});
  // b with channels reversed, as another writer might order them.
  Image reversed(kW, kH, {"moment2.B", "moment2.G", "moment2.R", "B", "G", "R"});
  reversed.attributes = b.image.attributes;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 6; ++c) reversed.at(x, y, 5 - c) = b.image.at(x, y, c);
  Image expected = merge_parts({a, b}, {}).image;
  Image got = merge_parts({a, as_part("b.exr", reversed)}, {}).image;
  EXPECT_EQ(expected.pixels, got.pixels);
}

}  // namespace
}  // namespace darkroom::testing
