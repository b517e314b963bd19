// Mitsuba 3's projector emitter: the irradiance a constant texture gives a plane facing it
// (closed form), its power as the flux through any such plane, and the texture placed as a
// perspective camera of the same field of view sees it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/image_io.h"
#include "renderer/emitter/projector.h"
#include "renderer/lights.h"
#include "renderer/render.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPiD = 3.14159265358979323846;

class ProjectorTest : public Mitsuba3BodyTest {};

// A 4 x 2 bitmap of distinct colours, looked up at its nearest texel.
BitmapTexture four_by_two() {
  BitmapTexture t;
  auto texels = std::make_shared<std::vector<Color>>();
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) texels->push_back(Color(float(i + 1), float(j + 1), 0.5f));
  t.texels = texels;
  t.width = 4;
  t.height = 2;
  t.filter = TextureFilter::Nearest;
  return t;
}

TEST_F(ProjectorTest, ConstantTextureGivesAPlaneFacingItUniformIrradiance) {
  // Projector 2 above the diffuse plane z = 0 (albedo 0.6), looking down, fov 90: irradiance
  // pi scale E / h^2 over |x|, |y| <= 2, so the plane's radiance is 0.6 scale E / h^2 = 0.45
  // there, 0 elsewhere. An orthographic camera shows [-4, 4]^2 in 16 x 16 pixels of 0.5.
  const Scene scene = scene_of(R"(
  <integrator type="direct"/>
  <sensor type="orthographic">
    <transform name="to_world"><scale x="4" y="4"/>
      <lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>
  <emitter type="projector">
    <float name="fov" value="90"/><float name="scale" value="1.5"/>
    <rgb name="irradiance" value="2"/>
    <transform name="to_world"><lookat origin="0, 0, 2" target="0, 0, 0" up="0, 1, 0"/></transform>
  </emitter>)");
  ASSERT_TRUE(scene.warnings.empty()) << scene.warnings[0];
  RenderSettings settings;
  settings.spp = 4;
  const Image image = render_scene(scene, settings).image;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      const bool inside = x >= 4 && x < 12 && y >= 4 && y < 12;
      EXPECT_NEAR(image.at(x, y, 0), inside ? 0.45 : 0, 1e-5) << x << "," << y;
    }
}

TEST_F(ProjectorTest, PowerIsTheFluxThroughAPlaneFacingIt) {
  // The irradiance on the plane z = h of the projector's frame, integrated on a fine grid,
  // equals projector_power for every h (a constant-irradiance texture of aspect 2: fov 70 along
  // x, half as wide along y).
  ProjectorLight light;
  light.tan_half_x = float(std::tan(35 * kPiD / 180));
  light.tan_half_y = light.tan_half_x / 2;
  light.scale = 0.7f;
  light.irradiance = ConstantTexture{Color(3)};
  light.to_world.setTranslation(V3f(1, 2, 3));
  light.to_local = light.to_world.inverse();
  for (double h : {0.5, 4.0}) {
    const int n = 360;  // the beam edges (at 1/12 and 11/12 of the grid) fall between cells
    const double wx = 2 * h * 1.2 * light.tan_half_x, wy = 2 * h * 1.2 * light.tan_half_y;
    double flux = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const V3f p(float(wx * ((i + 0.5) / n - 0.5)), float(wy * ((j + 0.5) / n - 0.5)), float(h));
        const ProjectorSample s = sample_projector(light, p + V3f(1, 2, 3));
        flux += luminance(s.radiance) * std::fabs(s.wi.z) * (wx / n) * (wy / n);  // E = L cos
      }
    EXPECT_NEAR(flux, projector_power(light), 1e-4 * projector_power(light)) << h;
  }
}

TEST_F(ProjectorTest, TheTextureLandsWhereAPerspectiveCameraOfTheSameFovSeesIt) {
  // A camera and a projector in the same frame with the same fov: the camera ray through film
  // position (fx, fy) of a W x H film reaches points lit by the texel at uv = (fx / W, fy / H).
  M44f to_world;
  to_world.setAxisAngle(normalize(V3f(1, 2, -1)), 0.7f);
  to_world[3][0] = 0.5f;
  to_world[3][1] = -1;
  to_world[3][2] = 2;
  Camera camera;
  camera.to_world = to_world;
  camera.width = 40;
  camera.height = 20;
  camera.tan_half_x = 0.8f;
  camera.tan_half_y = 0.4f;
  ProjectorLight light;
  light.to_world = to_world;
  light.to_local = to_world.inverse();
  light.tan_half_x = camera.tan_half_x;
  light.tan_half_y = camera.tan_half_y;
  light.irradiance = four_by_two();
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) {
      const float fx = (float(i) + 0.5f) * 10, fy = (float(j) + 0.5f) * 10;
      V3f o, d;
      camera_ray(camera, fx, fy, o, d);
      const V3f p = o + d * 3.0f;
      const ProjectorSample s = sample_projector(light, p);
      const V3f local = transform_point(light.to_local, p);
      const V3f axis = transform_vector(to_world, V3f(0, 0, 1));
      const float factor = kPi / (local.z * local.z * -dot(axis, s.wi));
      EXPECT_NEAR(s.radiance.x / factor, float(i + 1), 1e-4) << i << "," << j;
      EXPECT_NEAR(s.radiance.y / factor, float(j + 1), 1e-4) << i << "," << j;
      EXPECT_NEAR((s.position - o).length(), 0, 1e-5);
    }
  // Outside the image and behind the projector: nothing.
  EXPECT_TRUE(is_black(sample_projector(light, transform_point(to_world, V3f(0.9f, 0, 1))).radiance));
  EXPECT_TRUE(is_black(sample_projector(light, transform_point(to_world, V3f(0, 0, -1))).radiance));
}

TEST_F(ProjectorTest, FieldOfViewFollowsTheTexturesAspect) {
  // fov 60 along y: a constant texture is 1 x 1 (square), a 4 x 2 bitmap twice as wide.
  Image texels(4, 2, {"R", "G", "B"});
  std::fill(texels.pixels.begin(), texels.pixels.end(), 1.0f);
  write_image(path("wide.exr"), texels);
  const Scene scene = scene_of(R"(
  <emitter type="projector"><float name="fov" value="60"/><string name="fov_axis" value="y"/>
    <rgb name="irradiance" value="1"/></emitter>
  <emitter type="projector"><float name="fov" value="60"/><string name="fov_axis" value="y"/>
    <texture type="bitmap" name="irradiance"><string name="filename" value="wide.exr"/></texture>
  </emitter>)");
  ASSERT_EQ(scene.projectors.size(), 2u);
  const double t = std::tan(30 * kPiD / 180);
  EXPECT_NEAR(scene.projectors[0].tan_half_y, t, 1e-6);
  EXPECT_NEAR(scene.projectors[0].tan_half_x, t, 1e-6);
  EXPECT_NEAR(scene.projectors[1].tan_half_y, t, 1e-6);
  EXPECT_NEAR(scene.projectors[1].tan_half_x, 2 * t, 1e-6);
  EXPECT_EQ(LightSet(scene).size(), 2u);
}

}  // namespace
}  // namespace darkroom::testing
