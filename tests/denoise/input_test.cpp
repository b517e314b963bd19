// denoise's input: exrmerge's refusals word for word, and the split into halves.
#include <gtest/gtest.h>

#include "common/error.h"
#include "renderer/denoise/denoise_input.h"
#include "tests/denoise/denoise_fixtures.h"

namespace darkroom::denoise {
namespace {

using darkroom::testing::SyntheticRender;

MergePart part_of(const SyntheticRender& render, const std::string& name, std::int64_t begin,
                  std::int64_t end) {
  MergePart part;
  part.image = render.part(begin, end);
  part.header = read_part_header(name, part.image);
  return part;
}

std::string merge_error(const std::vector<MergePart>& parts) {
  try {
    merge_parts(parts, MergeOptions{});
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

std::string denoise_error(const std::vector<MergePart>& parts) {
  try {
    prepare_denoise_input(parts, InputOptions{}, [](const std::string&) {});
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

PartHeader header(std::int64_t begin, std::int64_t end, std::uint32_t seed = 0) {
  PartHeader h;
  h.info.samples = end - begin;
  h.info.ranges = {{begin, end}};
  h.info.seed = seed;
  return h;
}

TEST(DenoiseInput, RefusesWhatExrmergeRefusesWithItsWords) {
  SyntheticRender render{darkroom::testing::flat_wall(), 8, 6};
  SyntheticRender other_scene = render;
  other_scene.seed = 8;
  SyntheticRender smaller = render;
  smaller.width = 7;
  SyntheticRender no_aovs = render;
  no_aovs.aovs = false;
  std::vector<std::vector<MergePart>> cases;
  cases.push_back({part_of(render, "a.exr", 0, 8), part_of(render, "b.exr", 4, 12)});  // overlap
  cases.push_back({part_of(render, "a.exr", 0, 8), part_of(smaller, "b.exr", 8, 16)});  // size
  cases.push_back({part_of(render, "a.exr", 0, 8), part_of(no_aovs, "b.exr", 8, 16)});  // channels
  cases.push_back({part_of(render, "a.exr", 0, 8), part_of(other_scene, "b.exr", 8, 16)});  // seed
  cases.push_back({part_of(render, "a.exr", 0, 8), part_of(render, "b.exr", 12, 16)});  // gap
  {
    MergePart b = part_of(render, "b.exr", 8, 16);
    b.image.attributes["darkroom:sceneHash"] = std::string("0ther");
    b.header = read_part_header("b.exr", b.image);
    cases.push_back({part_of(render, "a.exr", 0, 8), b});  // scene
  }
  for (const auto& parts : cases) {
    const std::string expected = merge_error(parts);
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(denoise_error(parts), expected);
  }
}

TEST(DenoiseInput, SplitsContiguousPartsAtTheMiddleSample) {
  // Four parts given out of order: the first half is the first 32 samples.
  EXPECT_EQ(split_into_halves({header(48, 64), header(0, 16), header(32, 48), header(16, 32)}),
            (std::vector<int>{1, 0, 1, 0}));
  // Unequal parts: the prefix closest to half (40 of 64 beats 16).
  EXPECT_EQ(split_into_halves({header(0, 16), header(16, 40), header(40, 64)}),
            (std::vector<int>{0, 0, 1}));
  // Two renders of different seeds (merged with --force --allow-overlap): by seed.
  bool by_seed = false;
  EXPECT_EQ(split_into_halves({header(0, 16, 1), header(0, 16, 2), header(16, 32, 1)}, &by_seed),
            (std::vector<int>{0, 1, 0}));
  EXPECT_TRUE(by_seed);
  // One part, or a part holding every sample: no halves.
  EXPECT_TRUE(split_into_halves({header(0, 16)}).empty());
  EXPECT_TRUE(split_into_halves({header(0, 16), header(16, 16)}).empty());
}

TEST(DenoiseInput, HalvesAreTheMergesOfTheirParts) {
  SyntheticRender render{darkroom::testing::flat_wall(), 6, 5};
  std::vector<MergePart> parts = render.parts(32, 4);
  const DenoiseInput input = prepare_denoise_input(parts, InputOptions{}, [](const std::string&) {});
  ASSERT_TRUE(input.halves.has_value());
  const Half& a = (*input.halves)[0];
  const Half& b = (*input.halves)[1];
  EXPECT_EQ(a.samples, 16);
  EXPECT_EQ(b.samples, 16);
  EXPECT_EQ(a.ranges, (std::vector<SampleRange>{{0, 16}}));
  EXPECT_EQ(b.ranges, (std::vector<SampleRange>{{16, 32}}));
  const Image first = render.part(0, 16), whole = render.part(0, 32);
  const int g = a.image.channel_index("G");
  EXPECT_NEAR(a.image.at(3, 2, g), first.at(3, 2, 1), 1e-6);
  EXPECT_NEAR(input.merged.image.at(3, 2, g), whole.at(3, 2, 1), 1e-6);
  EXPECT_NEAR(0.5f * (a.image.at(3, 2, g) + b.image.at(3, 2, g)), whole.at(3, 2, 1), 1e-6);
}

}  // namespace
}  // namespace darkroom::denoise
