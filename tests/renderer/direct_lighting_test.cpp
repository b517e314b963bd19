// Analytic direct lighting on a diffuse plane (albedo rho, so L = rho/pi E), at the point the
// single centre pixel sees; the camera looks at it obliquely from far (clear of the lights) with a
// tiny fov so the pixel footprint changes E by < 1e-4 relative. Bounds: 4 standard errors + 2e-4
// relative.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "renderer/lights.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRho = 0.6;

class DirectLightingTest : public TempDirTest {
 protected:
  // The plane z = 0 (normal +z), seen from (40, 0, 30) at the origin.
  Scene plane_scene(const std::string& lights) {
    std::string body = R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="100"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>)" +
                       lights;
    write_text(path("plane.xml"), scene_xml(3, 3, "40,0,30", "0,0,0", "0,0,1", 0.01f, body, 2));
    return load_scene(path("plane.xml"));
  }
  ChannelStats centre(const Scene& scene, LightStrategy strategy, int spp) {
    RenderSettings settings;
    settings.spp = spp;
    settings.strategy = strategy;
    settings.crop = Window{1, 1, 1, 1};
    return channel_stats(render_scene(scene, settings).image, 0);
  }
  void expect_all_strategies(const Scene& scene, double exact, int spp, bool bsdf_only_too = true) {
    for (LightStrategy strategy :
         {LightStrategy::Mis, LightStrategy::LightOnly, LightStrategy::BsdfOnly}) {
      if (strategy == LightStrategy::BsdfOnly && !bsdf_only_too) continue;
      ChannelStats s = centre(scene, strategy, spp);
      fmt::print("strategy {}: {:.5f} +- {:.5f} (exact {:.5f})\n", int(strategy), s.mean,
                 s.standard_error, exact);
      EXPECT_NEAR(s.mean, exact, 4 * s.standard_error + 2e-4 * exact)
          << "strategy " << int(strategy) << " stderr " << s.standard_error;
    }
  }
};

TEST_F(DirectLightingTest, PointLightInverseSquareLaw) {
  // E = I / h^2 right below the light.
  Scene scene = plane_scene(R"(<emitter type="point"><point name="position" x="0" y="0" z="2"/>
    <rgb name="intensity" value="10"/></emitter>)");
  expect_all_strategies(scene, kRho / kPi * 10 / 4, 64, /*bsdf_only_too=*/false);
}

TEST_F(DirectLightingTest, ConstantBackgroundReachesEveryStrategyThroughBsdfSamples) {
  // A point light and a constant background over the plane: E = I / h^2 + pi Le. The background
  // is left to BSDF sampling, which `light` too counts with full weight (light pdf 0); the point
  // light only light sampling finds.
  Scene scene = plane_scene(R"(<emitter type="point"><point name="position" x="0" y="0" z="2"/>
    <rgb name="intensity" value="10"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.25"/></emitter>)");
  expect_all_strategies(scene, kRho / kPi * (10.0 / 4 + kPi * 0.25), 64, /*bsdf_only_too=*/false);
  // The background alone: no light to sample, every strategy the same.
  Scene sky = plane_scene(R"(<emitter type="constant"><rgb name="radiance" value="0.25"/></emitter>)");
  expect_all_strategies(sky, kRho * 0.25, 16);
}

TEST_F(DirectLightingTest, SphereLightSubtendedCone) {
  // A sphere of radius r, radiance Le, centre at height d on the normal: E = pi Le (r/d)^2.
  Scene scene = plane_scene(R"(<shape type="sphere"><point name="center" x="0" y="0" z="3"/>
    <float name="radius" value="1"/><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>)");
  expect_all_strategies(scene, kRho / kPi * kPi * 5 / 9, 16384);
}

TEST_F(DirectLightingTest, RectangleLightFormFactor) {
  // A 2a x 2b rectangle emitting down at height h: E = pi Le F with F = 4 F_corner, the
  // differential-element-to-parallel-rectangle factor (Howell's catalogue, B-3):
  // F_corner = 1/(2 pi) [X/sqrt(1+X^2) atan(Y/sqrt(1+X^2)) + Y/sqrt(1+Y^2) atan(X/sqrt(1+Y^2))].
  // At h = 0.8 and 1.5 its triangles (longest edge sqrt(5)) are sampled by solid angle, at 3 by
  // area (renderer/spherical_triangle.h).
  const double a = 1, b = 0.5, le = 3;
  for (double h : {0.8, 1.5, 3.0}) {
    double x = a / h, y = b / h;
    double f_corner = (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
                       y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
                      (2 * kPi);
    double exact = kRho / kPi * kPi * le * 4 * f_corner;
    // The rectangle [-1,1]^2 scaled to (a, b), flipped to face down (rotate 180 about x), at z = h.
    Scene scene = plane_scene(fmt::format(R"(<shape type="rectangle"><transform name="toWorld">
        <scale x="1" y="0.5" z="1"/><rotate x="1" angle="180"/><translate z="{}"/></transform>
      <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
      <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>)", h));
    SCOPED_TRACE(fmt::format("h = {}", h));
    expect_all_strategies(scene, exact, 16384);
  }
}

TEST_F(DirectLightingTest, DirectionalLightIrradianceTimesCosine) {
  // E cos(alpha) on the plane for light travelling at alpha from straight down, given by
  // `direction` or (Mitsuba's alternative) a to_world taking +z to that direction.
  const double alpha = 35 * kPi / 180, e = 2.5;
  std::string d = fmt::format("{},0,{}", std::sin(alpha), -std::cos(alpha));
  for (const std::string& emitter :
       {fmt::format(R"(<emitter type="directional"><vector name="direction" value="{}"/>
          <rgb name="irradiance" value="2.5"/></emitter>)", d),
        fmt::format(R"(<emitter type="directional"><transform name="toWorld">
          <lookat origin="0,0,0" target="{}" up="0,1,0"/></transform>
          <rgb name="irradiance" value="2.5"/></emitter>)", d)}) {
    Scene scene = plane_scene(emitter);
    ASSERT_EQ(scene.directional_lights.size(), 1u);
    expect_all_strategies(scene, kRho / kPi * e * std::cos(alpha), 16, /*bsdf_only_too=*/false);
  }
  // An occluder between the light and the point: nothing arrives.
  Scene shadowed = plane_scene(fmt::format(R"(<emitter type="directional"><vector name="direction" value="{}"/></emitter>
    <shape type="sphere"><point name="center" x="{}" y="0" z="{}"/><float name="radius" value="0.5"/></shape>)",
                                           d, -2 * std::sin(alpha), 2 * std::cos(alpha)));
  EXPECT_EQ(centre(shadowed, LightStrategy::Mis, 16).mean, 0.0);
}

TEST_F(DirectLightingTest, SpotLightInverseSquareAndFalloff) {
  // Spot at p aimed at t; the origin (the point seen) at angle psi off the axis, distance r,
  // incidence cos(theta) = h / r: E = I falloff(psi) cos(theta) / r^2, with Mitsuba's falloff
  // 1 inside beam_width, (cutoff - psi) / (cutoff - beam) between, 0 beyond the cutoff.
  const double intensity = 7, h = 3;
  auto spot = [&](double x, double aim_x, const std::string& angles) {
    return fmt::format(R"(<emitter type="spot"><rgb name="intensity" value="7"/>{}
      <transform name="toWorld"><lookat origin="{},0,{}" target="{},0,0" up="0,1,0"/></transform></emitter>)",
                       angles, x, h, aim_x);
  };
  // Aimed at the origin from (2, 0, 3): falloff 1.
  double r2 = 4 + h * h;
  expect_all_strategies(plane_scene(spot(2, 0, "")), kRho / kPi * intensity * (h / std::sqrt(r2)) / r2,
                        16, false);
  // Straight above, the axis tilted by psi = 20 degrees: half way between beam 10 and cutoff 30.
  const std::string angles = R"(<float name="cutoffAngle" value="30"/><float name="beamWidth" value="10"/>)";
  double psi = 20 * kPi / 180;
  expect_all_strategies(plane_scene(spot(0, h * std::tan(psi), angles)),
                        kRho / kPi * intensity * 0.5 / (h * h), 16, false);
  // Tilted by 35 degrees: outside the cutoff.
  EXPECT_EQ(centre(plane_scene(spot(0, h * std::tan(35 * kPi / 180), angles)), LightStrategy::Mis, 16).mean,
            0.0);
  // Mitsuba's defaults: cutoff 20 degrees, beam 3/4 of it.
  Scene scene = plane_scene(spot(0, 0, ""));
  EXPECT_NEAR(scene.spot_lights[0].cutoff_angle, 20 * kPi / 180, 1e-6);
  EXPECT_NEAR(scene.spot_lights[0].beam_width, 15 * kPi / 180, 1e-6);
}

TEST_F(DirectLightingTest, SpotLightProjectsItsTexture) {
  // Straight above the origin at height 3, the axis tilted in y so that the origin is seen at
  // uv = (1/2, 1/2 +- 1/4) of Mitsuba's projection uv = 1/2 + 1/2 (x, y) / (z tan cutoff); a
  // checkerboard shifted by uoffset 1/4 (u = 1/2 is a check edge) gives color0 at v = 3/4 and
  // color1 at v = 1/4. Beam 35 > tilt 22.8 degrees: no falloff.
  const double cutoff = 40 * kPi / 180, psi = std::atan(0.5 * std::tan(cutoff));
  auto scene = [&](double aim_y) {
    return plane_scene(fmt::format(R"(<emitter type="spot"><rgb name="intensity" value="9"/>
      <float name="cutoffAngle" value="40"/><float name="beamWidth" value="35"/>
      <texture type="checkerboard" name="texture"><rgb name="color0" value="1"/><rgb name="color1" value="0.25"/>
        <float name="uoffset" value="0.25"/></texture>
      <transform name="toWorld"><lookat origin="0,0,3" target="0,{},0" up="0,1,0"/></transform></emitter>)",
                                   aim_y));
  };
  expect_all_strategies(scene(-3 * std::tan(psi)), kRho / kPi * 9 * 1.0 / 9, 16, false);
  expect_all_strategies(scene(3 * std::tan(psi)), kRho / kPi * 9 * 0.25 / 9, 16, false);
  EXPECT_LT(centre(scene(3 * std::tan(psi)), LightStrategy::Mis, 16).standard_error, 1e-4);
  // The projection looks a texture up by uv: a solid (marble) texture is refused, with the line.
  try {
    plane_scene(R"(<emitter type="spot"><float name="cutoffAngle" value="40"/>
      <texture type="marble" name="texture"/></emitter>)");
    ADD_FAILURE() << "a marble spot texture was accepted";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("plane.xml:12: a spot 'texture' must be a 2-D texture"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(DirectLightingTest, LightChoiceHalvesBetweenFiniteLightsAndLightsAtInfinity) {
  // Plane [-100, 100]^2: bounding radius R = 100 sqrt(2). Powers: point 4 pi I, directional
  // pi R^2 E. The finite lights as a group get half, the lights at infinity the other half;
  // within a group half by power, half uniform. The constant background is no light choice.
  Scene scene = plane_scene(R"(<emitter type="point"><point name="position" x="0" y="0" z="2"/>
    <rgb name="intensity" value="1000"/></emitter>
    <emitter type="point"><point name="position" x="5" y="0" z="2"/>
    <rgb name="intensity" value="10"/></emitter>
    <emitter type="directional"><vector name="direction" value="0,0,-1"/><rgb name="irradiance" value="0.1"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.001"/></emitter>)");
  LightSet lights(scene);
  ASSERT_EQ(lights.size(), 3u);
  const double finite[2] = {4 * kPi * 1000, 4 * kPi * 10};
  double sum = 0;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(lights.choice_probability(i),
                (0.5 * finite[i] / (finite[0] + finite[1]) + 0.5 / 2) / 2, 1e-5) << i;
    sum += lights.choice_probability(i);
  }
  EXPECT_NEAR(lights.choice_probability(2), 0.5, 1e-6);
  EXPECT_NEAR(sum + lights.choice_probability(2), 1.0, 1e-6);
  // Two lights at infinity beside one finite light (the bathroom: window panel, sun and sky):
  // the finite light keeps half, not a third.
  Scene two_far = plane_scene(R"(<emitter type="point"><point name="position" x="0" y="0" z="2"/>
    <rgb name="intensity" value="1"/></emitter>
    <emitter type="directional"><vector name="direction" value="0,0,-1"/><rgb name="irradiance" value="0.1"/></emitter>
    <emitter type="directional"><vector name="direction" value="1,0,-1"/><rgb name="irradiance" value="0.3"/></emitter>)");
  LightSet two_far_lights(two_far);
  ASSERT_EQ(two_far_lights.size(), 3u);
  EXPECT_NEAR(two_far_lights.choice_probability(0), 0.5, 1e-6);
  EXPECT_NEAR(two_far_lights.choice_probability(1), 0.5 * (0.5 * 0.1 / 0.4 + 0.25), 1e-5);
  EXPECT_NEAR(two_far_lights.choice_probability(2), 0.5 * (0.5 * 0.3 / 0.4 + 0.25), 1e-5);
  // Only lights at infinity (an outdoor scene): they share everything, by the same rule.
  Scene outdoor = plane_scene(R"(<emitter type="directional"><vector name="direction" value="0,0,-1"/>
    <rgb name="irradiance" value="0.1"/></emitter>
    <emitter type="directional"><vector name="direction" value="1,0,-1"/>
    <rgb name="irradiance" value="0.3"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.001"/></emitter>)");
  LightSet outdoor_lights(outdoor);
  ASSERT_EQ(outdoor_lights.size(), 2u);
  EXPECT_NEAR(outdoor_lights.choice_probability(0), 0.5 * 0.1 / 0.4 + 0.25, 1e-5);
  EXPECT_NEAR(outdoor_lights.choice_probability(1), 0.5 * 0.3 / 0.4 + 0.25, 1e-5);
  // One lamp in a room open to a background (torrey's box): every light sample goes to the lamp,
  // and a BSDF-sampled ray that escapes takes the background with full weight (light pdf 0).
  Scene room = plane_scene(R"(<emitter type="point"><rgb name="intensity" value="1"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="100"/></emitter>)");
  LightSet room_lights(room);
  ASSERT_EQ(room_lights.size(), 1u);
  EXPECT_FLOAT_EQ(room_lights.choice_probability(0), 1.0f);
  for (const V3f& d : {V3f(0, 0, 1), V3f(0.6f, 0, 0.8f), V3f(0, -1, 0)}) {
    const auto escaped = room_lights.escaped(d);
    EXPECT_EQ(escaped[0].radiance, Color(100)) << d;
    EXPECT_EQ(escaped[0].pdf, 0.0f) << d;
  }
  // Uniform selection (Mitsuba 3's): every light alike, finite or at infinity.
  LightSet uniform(scene, LightSelection::Uniform);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(uniform.choice_probability(i), 1.0 / 3, 1e-6) << i;
  // Mitsuba's sampling_weight is not how lights are chosen here: a warning with file and line.
  Scene weighted = plane_scene(R"(<emitter type="point"><float name="samplingWeight" value="3"/></emitter>)");
  ASSERT_EQ(weighted.warnings.size(), 1u);
  EXPECT_NE(weighted.warnings[0].find("plane.xml:12: sampling_weight not supported"), std::string::npos)
      << weighted.warnings[0];
  EXPECT_TRUE(plane_scene(R"(<emitter type="point"><float name="samplingWeight" value="1"/></emitter>)")
                  .warnings.empty());
}

TEST_F(DirectLightingTest, EitherLightSelectionHasTheSameExpectation) {
  // Two point lights of powers 100:1 over the plane: E = I0 / h0^2 + I1 cos^3 / h1^2. Uniform
  // selection gives the faint light half the samples, power selection about a quarter; both
  // must give the exact value (the choice probability divides each light's sample).
  Scene scene = plane_scene(R"(<emitter type="point"><point name="position" x="0" y="0" z="2"/>
    <rgb name="intensity" value="100"/></emitter>
    <emitter type="point"><point name="position" x="1.5" y="0" z="2"/>
    <rgb name="intensity" value="1"/></emitter>)");
  const double cos1 = 2 / 2.5;  // the second light 2.5 away, 2 above
  const double exact = kRho / kPi * (100.0 / 4 + 1 * cos1 / (2.5 * 2.5));
  for (LightSelection selection : {LightSelection::Power, LightSelection::Uniform}) {
    RenderSettings settings;
    settings.spp = 65536;
    settings.light_selection = selection;
    settings.crop = Window{1, 1, 1, 1};
    const ChannelStats s = channel_stats(render_scene(scene, settings).image, 0);
    fmt::print("light selection {}: {:.5f} +- {:.5f} (exact {:.5f})\n", int(selection), s.mean,
               s.standard_error, exact);
    EXPECT_NEAR(s.mean, exact, 4 * s.standard_error + 2e-4 * exact) << int(selection);
  }
}

}  // namespace
}  // namespace darkroom::testing
