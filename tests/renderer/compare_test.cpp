// The statistical comparison (renderer/merge/compare.h) on real renders: two independent renders
// of one scene pass, for either sampler; a 1% brighter image fails, and so does a biased one
// (another path depth); NaN, infinity and zero-variance pixels are handled as stated.
#include "renderer/merge/compare.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/error.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

// A closed box under a ceiling light: much of its light is indirect, so the path depth matters.
const char* kBox = R"(
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.7"/></bsdf>
  <shape type="cube"><transform name="toWorld"><scale value="2"/></transform>
    <boolean name="flipNormals" value="true"/><ref id="white"/></shape>
  <shape type="sphere"><point name="center" x="0.6" y="-1.3" z="0.3"/><float name="radius" value="0.6"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.3, 0.8"/></bsdf></shape>
  <shape type="rectangle"><transform name="toWorld"><scale value="0.7"/><rotate x="1" angle="90"/><translate y="1.99"/></transform>
    <emitter type="area"><rgb name="radiance" value="8, 7, 6"/></emitter></shape>)";

// A plane under a point light: a sample varies only with its place in the pixel, so the
// per-sample variance is far below the floor and a 1% change is many floors away.
const char* kPointLitPlane = R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="100"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>
  <emitter type="point"><point name="position" x="0" y="0" z="3"/><rgb name="intensity" value="20"/></emitter>)";

class CompareTest : public TempDirTest {
 protected:
  Scene scene(const char* body, int max_depth) {
    const std::string file = path(fmt::format("s{}.xml", counter_++));
    write_text(file, scene_xml(12, 12, "0,0,-1.9", "0,0,0", "0,1,0", 80, body, max_depth));
    return load_scene(file);
  }
  Scene plane() {
    const std::string file = path(fmt::format("s{}.xml", counter_++));
    write_text(file, scene_xml(12, 12, "2,0,4", "0,0,0", "0,0,1", 40, kPointLitPlane, 2));
    return load_scene(file);
  }
  static MergePart part(const Scene& scene, int spp, std::uint32_t seed,
                        SamplerKind sampler = SamplerKind::Independent, std::int64_t offset = 0) {
    RenderSettings settings;
    settings.spp = spp;
    settings.seed = seed;
    settings.sampler = sampler;
    settings.sample_offset = offset;
    MergePart p;
    p.image = render_scene(scene, settings).image;
    p.header = read_part_header(fmt::format("seed{}.exr", seed), p.image);
    return p;
  }
  static void scale(MergePart& p, float factor) {
    for (int y = 0; y < p.image.height; ++y)
      for (int x = 0; x < p.image.width; ++x)
        for (int c = 0; c < 3; ++c) p.image.at(x, y, c) *= factor;
  }
  int counter_ = 0;
};

TEST_F(CompareTest, IndependentRendersOfOneScenePass) {
  Scene box = scene(kBox, 4);
  const MergePart reference = part(box, 1024, 1);
  for (SamplerKind sampler : {SamplerKind::Independent, SamplerKind::Sobol}) {
    // Equal sample counts (the reference's own noise counts) and a 16x smaller image.
    for (int spp : {1024, 64}) {
      CompareResult r = compare_to_reference(part(box, spp, 2, sampler), reference, {});
      fmt::print("{} {} spp: {:.4f}% pass, worst z {:.2f}\n", sampler_name(sampler), spp,
                 100 * r.passing_fraction(), r.worst.front().z);
      EXPECT_TRUE(r.passed) << sampler_name(sampler) << " " << spp << ": " << r.passing_fraction();
      EXPECT_EQ(r.channels, 12 * 12 * 3);
      EXPECT_EQ(r.non_finite, 0);
    }
  }
}

TEST_F(CompareTest, BiasIsCaught) {
  // Depth 4 against depth 3: the missing bounce is a few percent of the light.
  Scene box = scene(kBox, 4), shallower = scene(kBox, 3);
  const MergePart reference = part(box, 1024, 1);
  CompareResult r = compare_to_reference(part(shallower, 1024, 2), reference, {});
  fmt::print("depth 3 vs 4: {:.2f}% pass\n", 100 * r.passing_fraction());
  EXPECT_FALSE(r.passed);
  EXPECT_LT(r.worst.front().ours, r.worst.front().reference);
}

TEST_F(CompareTest, OnePercentBrighterFails) {
  Scene s = plane();
  const MergePart reference = part(s, 256, 1);
  MergePart ours = part(s, 256, 2);
  CompareResult same = compare_to_reference(ours, reference, {});
  EXPECT_TRUE(same.passed) << same.passing_fraction();
  EXPECT_GT(same.floored, same.channels / 2);  // most variances below the floor
  scale(ours, 1.01f);
  CompareResult brighter = compare_to_reference(ours, reference, {});
  fmt::print("1% brighter: {:.2f}% pass\n", 100 * brighter.passing_fraction());
  EXPECT_FALSE(brighter.passed);
}

TEST_F(CompareTest, NonFiniteAndZeroVarianceAndMitsubasStatistic) {
  Scene s = plane();
  const MergePart reference = part(s, 64, 1);
  MergePart ours = part(s, 64, 2);
  // Zero variance (an exact image against itself): z = 0, floored, passes.
  CompareResult itself = compare_to_reference(reference, reference, {});
  EXPECT_TRUE(itself.passed);
  EXPECT_EQ(itself.worst.front().z, 0.0);
  // A NaN fails its pixel channel and comes first among the worst; one of 432 is within the
  // 0.25% allowed, a second (an infinity) is not.
  ours.image.at(3, 4, 0) = std::numeric_limits<float>::quiet_NaN();
  CompareResult one_bad = compare_to_reference(ours, reference, {});
  EXPECT_EQ(one_bad.non_finite, 1);
  EXPECT_EQ(one_bad.passing, one_bad.channels - 1);
  EXPECT_TRUE(one_bad.passed);
  EXPECT_EQ(one_bad.worst[0].z, std::numeric_limits<double>::infinity());
  EXPECT_EQ(one_bad.worst[0].x, 3);
  EXPECT_FALSE(compare_to_reference(ours, reference, {.pass_fraction = 1.0}).passed);
  ours.image.at(5, 6, 2) = std::numeric_limits<float>::infinity();
  CompareResult two_bad = compare_to_reference(ours, reference, {});
  EXPECT_EQ(two_bad.non_finite, 2);
  EXPECT_FALSE(two_bad.passed);
  // In the reference too.
  MergePart bad_reference = reference;
  bad_reference.image.at(1, 1, 1) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(compare_to_reference(part(s, 64, 2), bad_reference, {}).non_finite, 1);
  // Mitsuba's statistic leaves out the reference's noise: z larger by sqrt(2) at equal counts.
  MergePart clean = part(s, 64, 2);
  CompareParams with_noise{}, mitsuba{};
  with_noise.variance_floor = mitsuba.variance_floor = 1e-12;
  mitsuba.reference_noise = false;
  const double z1 = compare_to_reference(clean, reference, with_noise).worst.front().z;
  const double z2 = compare_to_reference(clean, reference, mitsuba).worst.front().z;
  EXPECT_NEAR(z2 / z1, std::sqrt(2.0), 1e-9);
}

// Mitsuba's layout: a plain reference (no darkroom:samples) and its per-sample variance as a
// separate RGB image. Built from our own reference's moment2, the test must give the same z as
// the moment2 path does with the reference's noise left out.
TEST_F(CompareTest, VarianceImageGivesTheMoment2Statistic) {
  Scene box = scene(kBox, 4);
  const MergePart reference = part(box, 512, 1), ours = part(box, 64, 2);
  const Image& r = reference.image;
  const double m = double(reference.header.info.samples);
  MergePart plain, variance;
  plain.image = Image::rgb(r.width, r.height);
  variance.image = Image::rgb(r.width, r.height);
  plain.header.name = "ref.exr";
  variance.header.name = "ref_var.exr";
  plain.header.plain = variance.header.plain = true;
  for (int y = 0; y < r.height; ++y)
    for (int x = 0; x < r.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double mean = r.at(x, y, c), m2 = r.at(x, y, r.channel_index(kMoment2Channels[c]));
        plain.image.at(x, y, c) = float(mean);
        variance.image.at(x, y, c) = float(std::max(0.0, m2 - mean * mean) * m / (m - 1));
      }
  CompareParams params;
  params.reference_noise = false;
  params.worst_count = 1000;
  const CompareResult from_moments = compare_to_reference(ours, reference, params);
  const CompareResult from_image = compare_to_reference(ours, plain, params, 0, &variance);
  EXPECT_EQ(from_image.reference_samples, 0);
  EXPECT_EQ(from_image.passing, from_moments.passing);
  EXPECT_EQ(from_image.floored, from_moments.floored);
  ASSERT_EQ(from_image.worst.size(), from_moments.worst.size());
  for (std::size_t i = 0; i < from_image.worst.size(); ++i)
    EXPECT_NEAR(from_image.worst[i].z, from_moments.worst[i].z, 1e-5 * from_moments.worst[i].z);
  // The reference's noise cannot be added without its sample count: asked for, it is left out.
  params.reference_noise = true;
  EXPECT_NEAR(compare_to_reference(ours, plain, params, 0, &variance).worst[0].z,
              from_moments.worst[0].z, 1e-5 * from_moments.worst[0].z);
  // Without a variance image a plain reference is refused, naming it.
  EXPECT_THROW(compare_to_reference(ours, plain, params), UserError);
  MergePart cropped = variance;
  cropped.image = crop(variance.image, Window{0, 0, 6, 12});
  EXPECT_THROW(compare_to_reference(ours, plain, params, 0, &cropped), UserError);
}

// Mitsuba's X, Y, Z: on one pixel the statistic by hand. Ours (1, 0, 0) against a black
// reference of per-sample variance (v, v, v), n = 100: X = 0.412453, Y = 0.212671,
// Z = 0.019334; the variance converted as a colour gives v times the matrix's row sums
// (0.950456, 1, 1.088754), floored after the conversion.
TEST_F(CompareTest, XyzChannelsAsMitsubaConvertsThem) {
  auto one_pixel = [](const char* name, float r, float g, float b) {
    MergePart p;
    p.header.name = name;
    p.header.plain = true;
    p.image = Image::rgb(1, 1);
    p.image.at(0, 0, 0) = r;
    p.image.at(0, 0, 1) = g;
    p.image.at(0, 0, 2) = b;
    return p;
  };
  const MergePart ours = one_pixel("ours.exr", 1, 0, 0), black = one_pixel("ref.exr", 0, 0, 0);
  CompareParams params = mitsuba_compare_params();
  params.worst_count = 3;
  const MergePart unit = one_pixel("var.exr", 1, 1, 1);
  CompareResult r = compare_to_reference(ours, black, params, 100, &unit);
  ASSERT_EQ(r.worst.size(), 3u);
  const double row_sums[3] = {0.950456, 1.0, 1.088754};
  const double xyz[3] = {0.412453, 0.212671, 0.019334};
  for (const PixelComparison& pc : r.worst) {
    EXPECT_NEAR(pc.ours, xyz[pc.channel], 1e-7);
    EXPECT_NEAR(pc.z, xyz[pc.channel] * std::sqrt(100 / row_sums[pc.channel]), 1e-6);
  }
  EXPECT_EQ(r.floored, 0);
  // v = 1e-5: each converted variance is below the floor 1e-4 and raised to it.
  const MergePart tiny = one_pixel("var.exr", 1e-5f, 1e-5f, 1e-5f);
  r = compare_to_reference(ours, black, params, 100, &tiny);
  EXPECT_EQ(r.floored, 3);
  EXPECT_NEAR(r.worst[0].z, 0.412453 * std::sqrt(100 / 1e-4), 1e-3);
  // In R, G, B the same pixel fails in R only, with z = 1 * sqrt(100 / 1).
  params.xyz = false;
  r = compare_to_reference(ours, black, params, 100, &unit);
  EXPECT_EQ(r.worst[0].channel, 0);
  EXPECT_NEAR(r.worst[0].z, 10, 1e-9);
  EXPECT_EQ(r.worst[1].z, 0);
}

TEST_F(CompareTest, MeanRatio) {
  Scene s = plane();
  const MergePart reference = part(s, 256, 1);
  MergePart ours = part(s, 256, 2);
  const CompareResult r = compare_to_reference(ours, reference, {});
  const double same = r.mean_ratio();
  EXPECT_NEAR(same, 1, 2e-3);
  EXPECT_GT(r.mean_ratio_error(), 0);
  EXPECT_LT(std::fabs(same - 1), 4 * r.mean_ratio_error());
  scale(ours, 1.01f);
  EXPECT_NEAR(compare_to_reference(ours, reference, {}).mean_ratio(), 1.01 * same, 1e-6);
}

TEST_F(CompareTest, SidakLevelAndRefusals) {
  Scene s = plane();
  const MergePart reference = part(s, 8, 1);
  CompareResult r = compare_to_reference(part(s, 8, 2), reference, {});
  EXPECT_NEAR(r.corrected_alpha, 1 - std::pow(0.99, 1.0 / 144), 1e-15);
  // A reference without moment2, or of one sample, or of another size: errors naming it.
  MergePart one = part(s, 1, 3);
  EXPECT_THROW(compare_to_reference(reference, one, {}), UserError);
  RenderSettings settings;
  settings.spp = 2;
  settings.crop = Window{0, 0, 6, 12};
  MergePart cropped;
  cropped.image = render_scene(s, settings).image;
  cropped.header = read_part_header("cropped.exr", cropped.image);
  EXPECT_THROW(compare_to_reference(cropped, reference, {}), UserError);
}

}  // namespace
}  // namespace darkroom::testing
