// The merge's refusals and their overrides, range arithmetic, and header validation.
#include <gtest/gtest.h>

#include "common/error.h"
#include "renderer/merge/merge.h"
#include "tests/renderer/merge/merge_fixtures.h"

namespace darkroom::testing {
namespace {

// The UserError message of fn, or "(no error)".
template <typename Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const UserError& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "in: " << (text)

TEST(MergeChecks, GapIsRefusedInOneLineNamingTheMissingSamples) {
  Samples s(4, 3, 40, 11);
  MergePart a = make_part(s, {"a.exr", 0, 10}), b = make_part(s, {"b.exr", 10, 15}),
            c = make_part(s, {"c.exr", 20, 25}), d = make_part(s, {"d.exr", 30, 40});
  const std::string message = error_of([&] { merge_parts({a, c, b, d}, {}); });
  EXPECT_CONTAINS(message,
                  "samples 15-20,25-30 are missing between the merged ranges 0-15,20-25,30-40");
  EXPECT_CONTAINS(message, "--allow-gaps");
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  // One contiguous cover, in any order and not starting at 0, is no gap.
  EXPECT_EQ(error_of([&] { merge_parts({b, a}, {}); }), "(no error)");
  EXPECT_EQ(error_of([&] { merge_parts({c}, {}); }), "(no error)");
  EXPECT_EQ(error_of([&] { merge_parts({a, c}, {.allow_gaps = true}); }), "(no error)");
}

TEST(MergeRanges, CoalesceSortsAndJoinsAdjacentAndOverlapping) {
  EXPECT_EQ(coalesce_ranges({{5, 8}, {0, 3}, {3, 5}, {10, 12}, {11, 14}, {20, 20}}),
            (std::vector<SampleRange>{{0, 8}, {10, 14}}));
  EXPECT_TRUE(coalesce_ranges({}).empty());
}

TEST(MergeRanges, GapsAreTheHolesBetweenRanges) {
  EXPECT_EQ(find_gaps({{0, 8}, {10, 14}, {20, 21}}), (std::vector<SampleRange>{{8, 10}, {14, 20}}));
  EXPECT_TRUE(find_gaps({{4, 8}}).empty()) << "not starting at 0 is no gap";
}

TEST(MergeChecks, RefusesDifferentResolution) {
  Samples small(4, 4, 8, 1), large(5, 4, 8, 1);
  MergePart a = make_part(small, {"a.exr", 0, 4}), b = make_part(large, {"b.exr", 4, 8});
  std::string message = error_of([&] { merge_parts({a, b}, {}); });
  EXPECT_CONTAINS(message, "cannot merge b.exr with a.exr: data window 5x4");
  EXPECT_CONTAINS(message, "4x4");
  // --force is about scenes, not sizes.
  EXPECT_CONTAINS(error_of([&] {
                    merge_parts({a, b}, {.force = true, .allow_overlap = true});
                  }),
                  "data window");
}

TEST(MergeChecks, RefusesDifferentDisplayWindow) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 4}), b = make_part(s, {"b.exr", 4, 8});
  b.image.display_window = {0, 0, 8, 8};
  EXPECT_CONTAINS(error_of([&] { check_layout(a, b); }),
                  "b.exr with a.exr: display window 8x8 at (0,0)");
}

TEST(MergeChecks, RefusesDifferentChannels) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 4}),
            b = make_part(s, {"b.exr", 4, 8, "cafe0123", 7, 5, false});
  EXPECT_CONTAINS(
      error_of([&] {
        merge_parts({a, b}, {});
      }),
      "cannot merge b.exr with a.exr: different channels (it lacks moment2.B,moment2.G,moment2.R)");
  EXPECT_CONTAINS(error_of([&] {
                    merge_parts({b, a}, {});
                  }),
                  "(it has moment2.B,moment2.G,moment2.R too)");
}

TEST(MergeChecks, DerivedChannelsDoNotCountAsDifferent) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 2}), b = make_part(s, {"b.exr", 2, 4}),
            c = make_part(s, {"c.exr", 4, 8});
  Image ab = merge_parts({a, b}, {}).image;  // has stderr.*
  ASSERT_GE(ab.channel_index(kStderrChannels[0]), 0);
  EXPECT_NO_THROW(check_layout(c, as_part("ab.exr", ab)));
}

TEST(MergeChecks, RefusesDifferentSceneHashUnlessForced) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 4}), b = make_part(s, {"b.exr", 4, 8, "beef4567"});
  EXPECT_EQ(error_of([&] {
              merge_parts({a, b}, {});
            }),
            "cannot merge b.exr with a.exr: scene hash beef4567 differs from cafe0123 (--force "
            "merges anyway)");
  MergeResult forced = merge_parts({a, b}, {.force = true});
  ASSERT_FALSE(forced.report.warnings.empty());
  EXPECT_CONTAINS(forced.report.warnings.front(), "b.exr: from a different scene than a.exr");
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(forced.image.attributes, info));
  EXPECT_EQ(info.scene_hash, "mixed:cafe0123+beef4567")
      << "a forced mix must not pass as either scene";
  EXPECT_EQ(std::get<std::string>(forced.image.attributes.at(kInputHashesAttribute)),
            "cafe0123,beef4567");
}

TEST(MergeChecks, RefusesDifferentMaxDepthUnlessForced) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 4}), b = make_part(s, {"b.exr", 4, 8, "cafe0123", 7, 3});
  EXPECT_CONTAINS(error_of([&] {
                    merge_parts({a, b}, {});
                  }),
                  "b.exr with a.exr: max depth 3 differs from 5");
  EXPECT_TRUE(check_same_scene(a.header, b.header, true));
}

TEST(MergeChecks, RefusesOverlapUnlessAllowed) {
  Samples s(4, 4, 16, 1);
  MergePart a = make_part(s, {"a.exr", 0, 8}), b = make_part(s, {"b.exr", 8, 12}),
            c = make_part(s, {"c.exr", 6, 16});
  std::string message = error_of([&] { merge_parts({a, b, c}, {}); });
  EXPECT_CONTAINS(message, "cannot merge c.exr with a.exr: both hold samples 6-8");
  EXPECT_CONTAINS(message, "fake convergence");
  MergePart same = make_part(s, {"a-copy.exr", 0, 8});
  EXPECT_CONTAINS(error_of([&] { merge_parts({a, same}, {}); }), "both hold samples 0-8");

  MergeResult allowed = merge_parts({a, b, c}, {.allow_overlap = true});
  EXPECT_EQ(allowed.report.total_samples, 22);
  EXPECT_EQ(allowed.report.ranges, (std::vector<SampleRange>{{0, 16}}));
  EXPECT_CONTAINS(allowed.report.warnings.front(), "c.exr: sample ranges overlap");
  // Still a consistent partial: the 6 repeated samples are counted as unranged.
  PartHeader header = read_part_header("allowed.exr", allowed.image);
  EXPECT_EQ(header.info.samples, 22);
  EXPECT_EQ(header.unranged_samples, 6);
}

TEST(MergeChecks, OverlapWithDifferentSeedsSaysSo) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 8}), b = make_part(s, {"b.exr", 0, 8, "cafe0123", 99});
  EXPECT_CONTAINS(error_of([&] { merge_parts({a, b}, {}); }), "0-8, though with different seeds");
}

TEST(MergeChecks, RefusesOtherSeedsOrSamplersUnlessForced) {
  // Other seeds or another sampler are other random numbers: under Sobol two seeds are two
  // scrambles whose union is no stratified sequence, nor the full render of the range.
  Samples s(4, 4, 16, 1);
  MergePart a = make_part(s, {"a.exr", 0, 8}), b = make_part(s, {"b.exr", 8, 16, "cafe0123", 99});
  EXPECT_CONTAINS(error_of([&] { merge_parts({a, b}, {}); }),
                  "cannot merge b.exr with a.exr: seed 99 differs from 7 (--force merges anyway)");
  MergePart sobol = make_part(s, {"sobol.exr", 8, 16});
  sobol.header.info.sampler = "sobol";
  sobol.image.attributes["darkroom:sampler"] = std::string("sobol");
  EXPECT_CONTAINS(error_of([&] { merge_parts({a, sobol}, {}); }),
                  "cannot merge sobol.exr with a.exr: sampler sobol differs from independent");
  MergeResult forced = merge_parts({a, sobol}, {.force = true});
  EXPECT_CONTAINS(forced.report.warnings.front(), "sobol.exr: another sampler, strategy or seed than a.exr");
  EXPECT_EQ(read_part_header("m.exr", forced.image).info.sampler, "mixed");
  // Parts that agree keep their sampler in the merged header.
  MergePart sobol_a = make_part(s, {"sa.exr", 0, 8});
  sobol_a.header.info.sampler = "sobol";
  MergeResult same = merge_parts({sobol_a, sobol}, {});
  EXPECT_EQ(read_part_header("m.exr", same.image).info.sampler, "sobol");
  // A file from before darkroom:sampler existed was an independent render.
  Image old = make_part_image(s, {"old.exr", 0, 8});
  old.attributes.erase("darkroom:sampler");
  EXPECT_EQ(read_part_header("old.exr", old).info.sampler, "independent");
}

TEST(MergeChecks, RefusesOtherLightStrategiesUnlessForced) {
  // render --strategy bsdf and mis estimate one mean, but their samples are not those of one
  // render of the whole range: refused like another sampler, "mixed" when forced.
  Samples s(4, 4, 16, 1);
  auto part_with = [&](const std::string& name, std::int64_t begin, std::int64_t end,
                       const std::string& strategy) {
    Image image = make_part_image(s, {name, begin, end});
    image.attributes["darkroom:strategy"] = strategy;
    return as_part(name, image);
  };
  MergePart mis = part_with("mis.exr", 0, 8, "mis"), bsdf = part_with("bsdf.exr", 8, 16, "bsdf");
  EXPECT_EQ(bsdf.header.info.strategy, "bsdf");
  EXPECT_CONTAINS(error_of([&] { merge_parts({mis, bsdf}, {}); }),
                  "cannot merge bsdf.exr with mis.exr: strategy bsdf differs from mis (--force merges anyway)");
  MergeResult forced = merge_parts({mis, bsdf}, {.force = true});
  EXPECT_CONTAINS(forced.report.warnings.front(), "bsdf.exr: another sampler, strategy or seed than mis.exr");
  EXPECT_EQ(read_part_header("m.exr", forced.image).info.strategy, "mixed");
  MergeResult same = merge_parts({part_with("l1.exr", 0, 8, "light"), part_with("l2.exr", 8, 16, "light")}, {});
  EXPECT_EQ(read_part_header("m.exr", same.image).info.strategy, "light");
  // A file from before darkroom:strategy existed was an MIS render.
  Image old = make_part_image(s, {"old.exr", 0, 8});
  old.attributes.erase("darkroom:strategy");
  EXPECT_EQ(read_part_header("old.exr", old).info.strategy, "mis");
  EXPECT_NO_THROW(merge_parts({as_part("old.exr", old), mis}, {.allow_overlap = true}));
}

TEST(MergeChecks, HeaderInconsistentWithItsRangesIsABadPart) {
  Samples s(4, 4, 8, 1);
  Image image = make_part_image(s, {"a.exr", 0, 8});
  image.attributes["darkroom:samples"] = 12;
  EXPECT_EQ(error_of([&] { read_part_header("a.exr", image); }),
            "a.exr: darkroom:samples is 12 but darkroom:sampleRanges '0-8' hold 8");
  image.attributes["darkroom:samples"] = 8;
  image.attributes["darkroom:sampleRanges"] = std::string("0-5,3-6");
  EXPECT_CONTAINS(error_of([&] { read_part_header("a.exr", image); }),
                  "a.exr: darkroom:sampleRanges '0-5,3-6' overlaps itself");
  image.attributes["darkroom:sampleRanges"] = std::string("0-x");
  EXPECT_CONTAINS(error_of([&] { read_part_header("a.exr", image); }),
                  "a.exr: darkroom:sampleRanges");
  image.attributes["darkroom:sampleRanges"] = std::string("0-8");
  image.attributes["darkroom:samples"] = std::string("8");
  EXPECT_CONTAINS(error_of([&] { read_part_header("a.exr", image); }),
                  "a.exr: attribute darkroom:samples has the wrong type");
}

// Found while writing fuzz_exr_part: a range of 2^63 - 1 samples plus unranged ones overflowed
// the int64 sum (undefined behaviour; this test fails under the asan preset without the fix).
TEST(MergeChecks, HugeRangeWithUnrangedSamplesIsABadPartNotAnOverflow) {
  Samples s(4, 4, 8, 1);
  Image image = make_part_image(s, {"a.exr", 0, 8});
  image.attributes["darkroom:samples"] = 5;
  image.attributes["darkroom:sampleRanges"] = std::string("0-9223372036854775807");
  image.attributes["darkroom:unrangedSamples"] = 5;
  EXPECT_EQ(error_of([&] { read_part_header("a.exr", image); }),
            "a.exr: darkroom:samples is 5 but darkroom:sampleRanges '0-9223372036854775807' hold "
            "9223372036854775807 (+5 unranged)");
}

TEST(MergeChecks, PartWithoutRangesIsUnrangedWithAWarning) {
  Samples s(4, 4, 8, 1);
  MergePart a = make_part(s, {"a.exr", 0, 4});
  Image image = make_part_image(s, {"b.exr", 4, 8});
  image.attributes.erase("darkroom:sampleRanges");
  MergePart b = as_part("b.exr", image);
  EXPECT_EQ(b.header.unranged_samples, 4);
  MergeResult result = merge_parts({a, b}, {});
  EXPECT_EQ(result.report.total_samples, 8);
  EXPECT_CONTAINS(result.report.warnings.front(), "b.exr: no sample ranges");
  EXPECT_EQ(std::get<int>(result.image.attributes.at(kUnrangedSamplesAttribute)), 4);
}

TEST(MergeChecks, NothingToMerge) {
  MergeAccumulator empty({});
  EXPECT_CONTAINS(error_of([&] { empty.finish(); }), "nothing to merge");
}

}  // namespace
}  // namespace darkroom::testing
