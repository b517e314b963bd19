// darkroom-submit's range arithmetic and part names (tools/submit/submit_plan.h).
#include "tools/submit/submit_plan.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace darkroom::submit {
namespace {

using Ranges = std::vector<SampleRange>;

TEST(SubmitPlan, SplitEvenlyIsAContiguousCoverLargestFirst) {
  EXPECT_EQ(split_evenly({0, 10}, 3), (Ranges{{0, 4}, {4, 7}, {7, 10}}));
  EXPECT_EQ(split_evenly({5, 9}, 4), (Ranges{{5, 6}, {6, 7}, {7, 8}, {8, 9}}));
  EXPECT_EQ(split_evenly({0, 7}, 1), (Ranges{{0, 7}}));
  EXPECT_THROW(split_evenly({0, 3}, 4), UserError);
  EXPECT_THROW(split_evenly({0, 3}, 0), UserError);
}

TEST(SubmitPlan, MissingRangesAreTheHolesCutToThePartSize) {
  EXPECT_EQ(missing_ranges(100, {}, 40), (Ranges{{0, 34}, {34, 67}, {67, 100}}));
  EXPECT_EQ(missing_ranges(100, {{0, 100}}, 25), Ranges{});
  // A part stopped early at 30 of [0, 50): the rest of its range is a new range; unordered input.
  EXPECT_EQ(missing_ranges(100, {{50, 100}, {0, 30}}, 50), (Ranges{{30, 50}}));
  EXPECT_EQ(missing_ranges(64, {{16, 32}, {48, 64}}, 16), (Ranges{{0, 16}, {32, 48}}));
}

TEST(SubmitPlan, PartNamesSortByRangeAndParseBack) {
  Plan plan;
  plan.total = 2048;
  EXPECT_EQ(part_file_name(plan, {128, 256}), "part_0128-0256.exr");
  SampleRange range;
  ASSERT_TRUE(parse_part_file_name("part_0128-0256.exr", range));
  EXPECT_EQ(range, (SampleRange{128, 256}));
  EXPECT_FALSE(parse_part_file_name("part_0128-0256.exr.state", range));
  EXPECT_FALSE(parse_part_file_name(".part_0128-0256.exr.tmp-77-0a.exr", range));
  EXPECT_FALSE(parse_part_file_name("part_0256-0128.exr", range));
}

}  // namespace
}  // namespace darkroom::submit
