// Area emitters whose radiance is a texture (Mitsuba 3's area light: the texture at the point's
// uv), and nested objects no builder reads, which must be warnings, never silence.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/render.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class TexturedEmitterTest : public TempDirTest {
 protected:
  // An emitting `shape` (rectangle or disk) at z = 1 facing down, with a checkerboard of
  // radiance 4 and 1 (checks half a unit of uv); with `plane`, a diffuse plane z = 0 (albedo 0.5)
  // below it. The camera: w x w pixels from origin towards target with this fov.
  Scene checker_light(const std::string& shape, bool plane, int w, const std::string& origin,
                      const std::string& target, float fov) {
    const std::string body = fmt::format(R"(
  <shape type="{}"><transform name="to_world"><rotate x="1" angle="180"/><translate z="1"/></transform>
    <emitter type="area"><texture type="checkerboard" name="radiance">
      <rgb name="color0" value="4"/><rgb name="color1" value="1"/></texture></emitter></shape>{})",
                                         shape, plane ? R"(
  <shape type="rectangle"><transform name="to_world"><scale value="20"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>)" : "");
    write_text(path("s.xml"), scene_xml(w, w, origin, target, "0,1,0", fov, body, -1, true));
    return load_scene(path("s.xml"));
  }
};

TEST_F(TexturedEmitterTest, SeenDirectlyTheEmitterShowsItsTexture) {
  // From below (its front, after the rotation), each quadrant of the rectangle's uv square
  // shows its check, exactly: the camera's 2.2 degrees at distance 51 see about +-0.98.
  const Scene scene = checker_light("rectangle", false, 20, "0,0,-50", "0,0,1", 2.2f);
  ASSERT_TRUE(scene.shapes[0].emission_texture.has_value());
  EXPECT_NEAR(luminance(scene.shapes[0].emission), 2.5, 1e-5);  // the mean, for light choice
  RenderSettings settings;
  settings.spp = 4;
  settings.max_depth = 1;
  const Image image = render_scene(scene, settings).image;
  const float a = image.at(3, 3, 0), b = image.at(16, 3, 0), c = image.at(3, 16, 0),
              d = image.at(16, 16, 0);
  EXPECT_TRUE((a == 4 && d == 4 && b == 1 && c == 1) || (a == 1 && d == 1 && b == 4 && c == 4))
      << a << " " << b << " " << c << " " << d;
}

TEST_F(TexturedEmitterTest, LightSamplingAgreesWithBsdfSamplingOnEveryShape) {
  // The plane's point below the light's centre, seen from far above at a slant: its radiance
  // by light sampling (the texture at the sampled point's uv) and by BSDF sampling (at the
  // hit's uv) must agree.
  for (const char* shape : {"rectangle", "disk"}) {
    const Scene scene = checker_light(shape, true, 3, "40,0,30", "0,0,0", 0.01f);
    ChannelStats by[2];
    int k = 0;
    for (LightStrategy strategy : {LightStrategy::LightOnly, LightStrategy::BsdfOnly}) {
      RenderSettings settings;
      settings.spp = 8192;
      settings.strategy = strategy;
      settings.crop = Window{1, 1, 1, 1};
      settings.max_depth = 2;
      by[k++] = channel_stats(render_scene(scene, settings).image, 0);
    }
    ASSERT_GT(by[0].mean, 0.1) << shape;
    EXPECT_NEAR(by[0].mean, by[1].mean, 4 * std::hypot(by[0].standard_error, by[1].standard_error))
        << shape;
  }
}

TEST_F(TexturedEmitterTest, ANestedObjectNoBuilderReadsIsAWarning) {
  // A texture for a parameter diffuse does not have, and a spot's nested BSDF.
  write_text(path("s.xml"), R"(<scene version="3.0.0">
  <shape type="sphere"><bsdf type="diffuse">
    <texture type="checkerboard" name="roughness"/></bsdf></shape>
  <emitter type="spot"><bsdf type="diffuse"/></emitter>
</scene>)");
  const Scene scene = load_scene(path("s.xml"));
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_NE(all.find("s.xml:3: bsdf 'diffuse': nested <texture> 'roughness' is not supported; "
                     "ignored"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("s.xml:4: emitter 'spot': nested <bsdf> is not supported; ignored"),
            std::string::npos)
      << all;
}

}  // namespace
}  // namespace darkroom::testing
