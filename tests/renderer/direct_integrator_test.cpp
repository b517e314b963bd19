// Mitsuba's `direct` integrator against `path` with max_depth 2 (the same integral: emitters
// seen plus one reflection), for several emitter/BSDF sample counts, which may change the
// variance but never the mean; hide_emitters; and how <integrator> elements are read.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class DirectIntegratorTest : public TempDirTest {
 protected:
  // A diffuse floor and sphere under a rectangle light the camera also sees, in a Mitsuba 3 file.
  // defines: fov and target, to look at one point of the floor.
  Scene scene_with(const std::string& integrator,
                   const std::map<std::string, std::string>& defines = {}) {
    write_text(path("s.xml"), fmt::format(R"(<scene version="3.0.0">
  {}<default name="fov" value="60"/><default name="target" value="0, 0, 0.8"/>
  <sensor type="perspective"><float name="fov" value="$fov"/>
    <transform name="to_world"><lookat origin="0, -4, 2.5" target="$target" up="0, 0, 1"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
  </sensor>
  <shape type="rectangle"><transform name="to_world"><scale value="3"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>
  <shape type="sphere"><point name="center" value="0.3, 0, 0.6"/><float name="radius" value="0.6"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.4, 0.7, 0.5"/></bsdf></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="1.2"/>
      <rotate value="1, 0, 0" angle="160"/><translate value="-0.5, 0.5, 2.2"/></transform>
    <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>
</scene>)", integrator));
    return load_scene(path("s.xml"), defines);
  }
  static ChannelStats render_mean(const Scene& scene, int spp, int channel = 1) {
    RenderSettings settings;
    settings.spp = spp;
    settings.seed = 11;
    return channel_stats(render_scene(scene, settings).image, channel);
  }
};

TEST_F(DirectIntegratorTest, EqualsPathWithMaxDepthTwoForEverySampleCount) {
  const Scene path_scene =
      scene_with(R"(<integrator type="path"><integer name="max_depth" value="2"/></integrator>)");
  ASSERT_TRUE(path_scene.warnings.empty()) << path_scene.warnings[0];
  const int spp = 1024;
  ASSERT_GT(render_mean(path_scene, spp).mean, 0.05);
  std::map<std::pair<int, int>, double> standard_error;
  for (auto [emitter, bsdf] : std::vector<std::pair<int, int>>{{1, 1}, {4, 4}, {3, 0}, {0, 3}, {2, 5}}) {
    const Scene scene = scene_with(fmt::format(
        R"(<integrator type="direct"><integer name="emitter_samples" value="{}"/>
          <integer name="bsdf_samples" value="{}"/></integrator>)", emitter, bsdf));
    ASSERT_EQ(scene.integrator.type, IntegratorSettings::Type::Direct);
    ASSERT_TRUE(scene.warnings.empty()) << scene.warnings[0];
    for (int channel = 0; channel < 3; ++channel) {
      const ChannelStats direct = render_mean(scene, spp, channel);
      const ChannelStats path_ref = render_mean(path_scene, spp, channel);
      const double tolerance =
          4 * std::hypot(direct.standard_error, path_ref.standard_error) + 1e-4 * path_ref.mean;
      EXPECT_NEAR(direct.mean, path_ref.mean, tolerance)
          << emitter << " emitter, " << bsdf << " bsdf samples, channel " << channel;
    }
    // The noise of the shading estimate alone: pixels that all see one lit point of the floor.
    const Scene floor_point = scene_with(fmt::format(
        R"(<integrator type="direct"><integer name="emitter_samples" value="{}"/>
          <integer name="bsdf_samples" value="{}"/></integrator>)", emitter, bsdf),
        {{"fov", "0.2"}, {"target", "-0.8, -0.5, 0"}});
    standard_error[{emitter, bsdf}] = render_mean(floor_point, 256).standard_error;
  }
  // More samples per hit: less noise at the same spp. On diffuse surfaces under a small light,
  // light sampling alone beats BSDF sampling alone.
  const auto se = [&](int emitter, int bsdf) { return standard_error[{emitter, bsdf}]; };
  fmt::print("standard errors (emitter, bsdf): (1,1) {:.5f} (4,4) {:.5f} (3,0) {:.5f} (0,3) {:.5f}\n",
             se(1, 1), se(4, 4), se(3, 0), se(0, 3));
  EXPECT_LT(se(4, 4), 0.8 * se(1, 1));
  EXPECT_LT(se(3, 0), 0.7 * se(0, 3));
}

TEST_F(DirectIntegratorTest, PointLightsCarryFullWeightForAnySampleCount) {
  // A delta light has no BSDF-sampling counterpart: its emitter samples average, unweighted.
  const std::string point = R"(<emitter type="point"><point name="position" value="1, -1, 2.5"/>
    <rgb name="intensity" value="4"/></emitter>)";
  const Scene path_scene = scene_with(
      R"(<integrator type="path"><integer name="max_depth" value="2"/></integrator>)" + point);
  const ChannelStats reference = render_mean(path_scene, 512);
  for (int emitter : {1, 3}) {
    const Scene scene = scene_with(fmt::format(
        R"(<integrator type="direct"><integer name="emitter_samples" value="{}"/></integrator>{})",
        emitter, point));
    const ChannelStats direct = render_mean(scene, 512);
    EXPECT_NEAR(direct.mean, reference.mean,
                4 * std::hypot(direct.standard_error, reference.standard_error) + 1e-4 * reference.mean)
        << emitter << " emitter samples";
  }
}

TEST_F(DirectIntegratorTest, EqualsPathUnderLightsAtInfinity) {
  // An env map and a constant background (both light-sampled and MIS-weighted where a BSDF
  // sample escapes) and a directional light (delta, an unbounded shadow ray), with the area light.
  // Without emitter samples the directional light is never found (as in Mitsuba): left out there.
  const auto lights = [](bool directional) {
    return fmt::format(
        R"(<emitter type="envmap"><string name="filename" value="{}"/>
    <float name="scale" value="0.5"/></emitter>
  <emitter type="constant"><rgb name="radiance" value="0.2"/></emitter>{})",
        DARKROOM_SOURCE_DIR "/scenes/textures/clear_sky.exr",
        directional ? R"(<emitter type="directional"><vector name="direction" value="0.3, 0.4, -1"/>
    <rgb name="irradiance" value="1.5"/></emitter>)"
                    : "");
  };
  const int spp = 512;
  for (auto [emitter, bsdf] : std::vector<std::pair<int, int>>{{1, 1}, {3, 0}, {0, 3}}) {
    const bool directional = emitter > 0;
    const Scene path_scene =
        scene_with(R"(<integrator type="path"><integer name="max_depth" value="2"/></integrator>)" +
                   lights(directional));
    ASSERT_TRUE(path_scene.warnings.empty()) << path_scene.warnings[0];
    ASSERT_TRUE(path_scene.envmap);
    ASSERT_EQ(path_scene.directional_lights.size(), directional ? 1u : 0u);
    const Scene scene = scene_with(fmt::format(
        R"(<integrator type="direct"><integer name="emitter_samples" value="{}"/>
          <integer name="bsdf_samples" value="{}"/></integrator>{})",
        emitter, bsdf, lights(directional)));
    ASSERT_TRUE(scene.warnings.empty()) << scene.warnings[0];
    for (int channel = 0; channel < 3; ++channel) {
      const ChannelStats direct = render_mean(scene, spp, channel);
      const ChannelStats path_ref = render_mean(path_scene, spp, channel);
      EXPECT_NEAR(
          direct.mean, path_ref.mean,
          4 * std::hypot(direct.standard_error, path_ref.standard_error) + 1e-4 * path_ref.mean)
          << emitter << " emitter, " << bsdf << " bsdf samples, channel " << channel;
    }
  }
}

TEST_F(DirectIntegratorTest, HideEmittersHidesOnlyWhatTheCameraSees) {
  // Camera rays that hit the light or leave the scene give 0; light reflected by the floor stays.
  const char* background = R"(<emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>)";
  for (const char* integrator : {"path", "direct"}) {
    const Scene shown = scene_with(fmt::format(R"(<integrator type="{}"/>{})", integrator, background));
    const Scene hidden = scene_with(fmt::format(
        R"(<integrator type="{}"><boolean name="hide_emitters" value="true"/></integrator>{})",
        integrator, background));
    EXPECT_TRUE(hidden.integrator.hide_emitters);
    RenderSettings settings;
    settings.spp = 64;
    const Image a = render_scene(shown, settings).image, b = render_scene(hidden, settings).image;
    int zero_only_hidden = 0, lit_in_both = 0;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        if (b.at(x, y, 1) == 0 && a.at(x, y, 1) > 0) ++zero_only_hidden;
        if (b.at(x, y, 1) > 0) ++lit_in_both;
        EXPECT_LE(b.at(x, y, 1), a.at(x, y, 1) + 1e-6) << integrator << " " << x << "," << y;
      }
    EXPECT_GT(zero_only_hidden, 0) << integrator;  // the sky above the floor's far edge
    EXPECT_GT(lit_in_both, 32) << integrator;
  }
}

TEST_F(DirectIntegratorTest, IntegratorElements) {
  Scene scene = scene_with(R"(<integrator type="moment">
    <integrator type="path"><integer name="max_depth" value="4"/><integer name="rr_depth" value="2"/></integrator>
  </integrator>)");
  EXPECT_EQ(scene.max_depth, 4);
  EXPECT_EQ(scene.integrator.rr_depth, 2);
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings[0];
  scene = scene_with(R"(<integrator type="direct"><integer name="shading_samples" value="3"/></integrator>)");
  EXPECT_EQ(scene.integrator.emitter_samples, 3);
  EXPECT_EQ(scene.integrator.bsdf_samples, 3);
  auto error_of = [&](const std::string& integrator) -> std::string {
    try {
      scene_with(integrator);
    } catch (const UserError& e) {
      return e.what();
    }
    return {};
  };
  std::string e = error_of(R"(<integrator type="aov"/>)");
  EXPECT_NE(e.find("s.xml:2: integrator 'aov' is not supported"), std::string::npos) << e;
  e = error_of(R"(<integrator type="direct"><integer name="shading_samples" value="3"/>
    <integer name="bsdf_samples" value="3"/></integrator>)");
  EXPECT_NE(e.find("s.xml:2: "), std::string::npos) << e;
  e = error_of(R"(<integrator type="direct"><integer name="shading_samples" value="0"/></integrator>)");
  EXPECT_NE(e.find("needs at least one emitter or BSDF sample"), std::string::npos) << e;
  e = error_of(R"(<integrator type="moment"/>)");
  EXPECT_NE(e.find("s.xml:2: integrator 'moment' needs exactly one"), std::string::npos) << e;
  e = error_of(R"(<integrator type="path"><integer name="rr_depth" value="0"/></integrator>)");
  EXPECT_NE(e.find("s.xml:2: rr_depth 0"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
