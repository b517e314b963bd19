// Determinism, for each sampler (renderer/sampler.h): bit-identical images for 1 and 2 threads;
// partial renders over disjoint sample ranges, averaged with weights = sample counts, equal one
// render over their union, and each sample's value is the same in whichever part it is drawn;
// a time limit stops at a whole-sample boundary; extreme settings stay bounded.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

// A small closed box with a ceiling light, a diffuse and a glossy block: every code path.
const char* kBoxBody = R"(
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="0.7"/></bsdf>
  <shape type="cube"><transform name="toWorld"><scale value="2"/></transform>
    <boolean name="flipNormals" value="true"/><ref id="white"/></shape>
  <shape type="cube"><transform name="toWorld"><scale value="0.5"/><translate x="-0.6" y="-1.5"/></transform>
    <bsdf type="blinn_microfacet"><rgb name="reflectance" value="0.8, 0.6, 0.3"/><float name="exponent" value="60"/></bsdf></shape>
  <shape type="sphere"><point name="center" x="0.8" y="-1.4" z="0.3"/><float name="radius" value="0.6"/>
    <bsdf type="plastic"><rgb name="reflectance" value="0.2, 0.3, 0.8"/></bsdf></shape>
  <shape type="rectangle"><transform name="toWorld"><scale value="0.5"/><rotate x="1" angle="90"/><translate y="1.99"/></transform>
    <emitter type="area"><rgb name="radiance" value="8, 7, 6"/></emitter></shape>
  <emitter type="point"><point name="position" x="1" y="1" z="-1"/><rgb name="intensity" value="0.5"/></emitter>)";

class DeterminismTest : public TempDirTest, public ::testing::WithParamInterface<SamplerKind> {
 protected:
  Scene box(int size = 16) {
    write_text(path("box.xml"), scene_xml(size, size, "0,0,-1.9", "0,0,0", "0,1,0", 80, kBoxBody));
    Scene scene = load_scene(path("box.xml"));
    scene.sampler = GetParam();  // as the file's <sampler> would say
    return scene;
  }
};

INSTANTIATE_TEST_SUITE_P(Samplers, DeterminismTest,
                         ::testing::Values(SamplerKind::Sobol, SamplerKind::Independent),
                         [](const auto& param_info) { return std::string(sampler_name(param_info.param)); });

TEST_P(DeterminismTest, BitIdenticalForOneAndTwoThreads) {
  Scene scene = box();
  RenderSettings settings;
  settings.spp = 8;
  settings.seed = 42;
  settings.aov_albedo = settings.aov_normal = true;
  Image one, two;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = render_scene(scene, settings).image;
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    two = render_scene(scene, settings).image;
  }
  ASSERT_EQ(one.pixels.size(), two.pixels.size());
  EXPECT_EQ(0,
            std::memcmp(one.pixels.data(), two.pixels.data(), one.pixels.size() * sizeof(float)));
  // And the seed matters.
  settings.seed = 43;
  Image other = render_scene(scene, settings).image;
  EXPECT_NE(0,
            std::memcmp(one.pixels.data(), other.pixels.data(), one.pixels.size() * sizeof(float)));
}

TEST_P(DeterminismTest, PartialRendersMergeToTheUnion) {
  Scene scene = box();
  auto run = [&](std::int64_t offset, std::int64_t spp) {
    RenderSettings settings;
    settings.spp = spp;
    settings.sample_offset = offset;
    settings.seed = 5;
    return render_scene(scene, settings);
  };
  RenderOutput a = run(0, 3), b = run(3, 9), c = run(12, 4), all = run(0, 16);
  EXPECT_EQ(a.info.ranges[0], (SampleRange{0, 3}));
  EXPECT_EQ(b.info.ranges[0], (SampleRange{3, 12}));
  double worst = 0;
  for (std::size_t i = 0; i < all.image.pixels.size(); ++i) {
    // Weighted by sample counts (the unweighted mean of pbrt's imgtool would be wrong here).
    double merged =
        (3.0 * a.image.pixels[i] + 9.0 * b.image.pixels[i] + 4.0 * c.image.pixels[i]) / 16.0;
    double reference = all.image.pixels[i];
    double rel = std::fabs(merged - reference) / std::max(std::fabs(reference), 1e-6);
    worst = std::max(worst, rel);
  }
  EXPECT_LE(worst, 1e-5);
  EXPECT_EQ(all.info.sampler, sampler_name(GetParam()));
}

TEST_P(DeterminismTest, EachSampleIsTheSameInWhicheverPartItIsDrawn) {
  // Bit for bit: one-sample renders of samples 0..n-1 (each at its own --sample-offset),
  // summed in sample order in double as render_scene sums, give exactly the n-sample render.
  // So a part holding [K, K+N) holds points K..K+N-1 of each pixel's sequence.
  Scene scene = box(8);
  const int n = 12;
  RenderSettings settings;
  settings.seed = 3;
  settings.spp = n;
  Image all = render_scene(scene, settings).image;
  std::vector<double> sum(all.pixels.size() / all.channels * 3, 0.0), sum2(sum.size(), 0.0);
  for (int j = 0; j < n; ++j) {
    settings.spp = 1;
    settings.sample_offset = j;
    Image one = render_scene(scene, settings).image;
    for (std::size_t p = 0; p < sum.size() / 3; ++p)
      for (int c = 0; c < 3; ++c) {
        const double v = one.pixels[p * one.channels + c];
        sum[3 * p + c] += v;
        sum2[3 * p + c] += v * v;
      }
  }
  for (std::size_t p = 0; p < sum.size() / 3; ++p)
    for (int c = 0; c < 3; ++c) {
      ASSERT_EQ(all.pixels[p * all.channels + c], float(sum[3 * p + c] * (1.0 / n))) << p;
      ASSERT_EQ(all.pixels[p * all.channels + 3 + c], float(sum2[3 * p + c] * (1.0 / n))) << p;
    }
}

TEST_P(DeterminismTest, CropEqualsTheSameRegionOfTheFullImage) {
  Scene scene = box();
  RenderSettings settings;
  settings.spp = 4;
  Image full = render_scene(scene, settings).image;
  settings.crop = Window{3, 5, 6, 4};
  Image crop = render_scene(scene, settings).image;
  EXPECT_EQ(crop.data_window, (Window{3, 5, 6, 4}));
  EXPECT_EQ(crop.display_window, (Window{0, 0, 16, 16}));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < full.channels; ++c) ASSERT_EQ(crop.at(x, y, c), full.at(x + 3, y + 5, c));
}

TEST_P(DeterminismTest, TimeLimitStopsAtAWholeSample) {
  Scene scene = box(64);
  RenderSettings settings;
  settings.spp = 1000000;
  settings.time_limit = 0.3;
  RenderOutput out = render_scene(scene, settings);
  EXPECT_GE(out.info.samples, 1);
  EXPECT_LT(out.info.samples, 1000000);
  EXPECT_EQ(out.info.ranges[0], (SampleRange{0, out.info.samples}));
  EXPECT_EQ(out.stats.paths, out.info.samples * 64 * 64);
  EXPECT_LT(out.stats.render_seconds, 3.0);
  // The samples it holds are the first ones: equal to a plain render of that many.
  RenderSettings plain;
  plain.spp = out.info.samples;
  Image reference = render_scene(scene, plain).image;
  EXPECT_EQ(0, std::memcmp(reference.pixels.data(), out.image.pixels.data(),
                           reference.pixels.size() * sizeof(float)));
}

TEST_P(DeterminismTest, ManySamplesDeepPathsAndEmptyScenes) {
  Scene scene = box(2);
  RenderSettings settings;
  settings.spp = 100000;
  RenderOutput many = render_scene(scene, settings);
  EXPECT_EQ(many.info.samples, 100000);
  for (float v : many.image.pixels) EXPECT_TRUE(std::isfinite(v));
  settings.spp = 64;
  settings.max_depth = 1000;
  RenderOutput deep = render_scene(scene, settings);
  for (float v : deep.image.pixels) EXPECT_TRUE(std::isfinite(v));

  write_text(path("empty.xml"), R"(<scene version="0.6.0"/>)");
  Scene empty = load_scene(path("empty.xml"));
  RenderSettings small;
  small.spp = 2;
  small.crop = Window{0, 0, 8, 8};
  RenderOutput nothing = render_scene(empty, small);
  for (float v : nothing.image.pixels) EXPECT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace darkroom::testing
