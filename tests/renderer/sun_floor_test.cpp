// scenes/sun_floor.xml, the scene compared with Cycles (tools/cycles/compare_scene.sh), against
// its exact answer: in direct light (max_depth 2) a Lambertian floor of reflectance rho under a
// directional light of irradiance E arriving at cos(theta) to its normal has radiance
// rho / pi * E * cos(theta) wherever it sees the light, and 0 in the cube's shadow. Pixels are
// classified by tracing the scene's own camera rays against the floor and the cube analytically.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "renderer/math.h"
#include "tests/renderer/render_test_util.h"

namespace darkroom::testing {
namespace {

const std::string kScene = DARKROOM_SOURCE_DIR "/scenes/sun_floor.xml";
// The scene's geometry (sun_floor.xml): floor y = 0 over |x|, |z| < 20, rho 0.5; cube
// [-0.5, 0.5] x [0, 1] x [-0.5, 0.5].
constexpr float kFloorHalf = 20, kFloorRho = 0.5f;
const V3f kCubeMin(-0.5f, 0, -0.5f), kCubeMax(0.5f, 1, 0.5f);

// Whether the ray o + t d, t in (0, t_max), meets the cube (slab test).
bool hits_cube(const V3f& o, const V3f& d, float t_max) {
  float t0 = 0, t1 = t_max;
  for (int a = 0; a < 3; ++a) {
    const float inv = 1 / d[a];
    float near = (kCubeMin[a] - o[a]) * inv, far = (kCubeMax[a] - o[a]) * inv;
    if (near > far) std::swap(near, far);
    t0 = std::max(t0, near);
    t1 = std::min(t1, far);
    if (t0 > t1) return false;
  }
  return true;
}

enum class Seen { LitFloor, ShadowedFloor, Other };

// What the camera sees through film point (fx, fy).
Seen classify(const Scene& scene, const V3f& towards_sun, float fx, float fy) {
  V3f o, d;
  camera_ray(scene.camera, fx, fy, o, d);
  if (!(d.y < 0)) return Seen::Other;
  const float t = -o.y / d.y;
  const V3f p = o + d * t;
  if (std::abs(p.x) >= kFloorHalf || std::abs(p.z) >= kFloorHalf || hits_cube(o, d, t))
    return Seen::Other;
  return hits_cube(p, towards_sun, 1e30f) ? Seen::ShadowedFloor : Seen::LitFloor;
}

// A pixel counts when a 5 x 5 grid over it, widened by half a pixel on each side, sees one thing.
Seen classify_pixel(const Scene& scene, const V3f& towards_sun, int x, int y) {
  const Seen first = classify(scene, towards_sun, float(x) - 0.5f, float(y) - 0.5f);
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 5; ++i)
      if (classify(scene, towards_sun, float(x) - 0.5f + 0.5f * float(i),
                   float(y) - 0.5f + 0.5f * float(j)) != first)
        return Seen::Other;
  return first;
}

TEST(SunFloorTest, DirectLightIsRhoOverPiTimesIrradianceTimesCosineAndZeroInTheShadow) {
  const Scene scene = load_scene(kScene, {{"resx", "160"}, {"resy", "96"}, {"depth", "2"}});
  ASSERT_EQ(scene.directional_lights.size(), 1u);
  const DirectionalLight& sun = scene.directional_lights[0];
  const V3f towards_sun = -normalize(sun.direction);
  ASSERT_GT(towards_sun.y, 0);
  RenderSettings settings;
  settings.spp = 16;
  const Image image = render_scene(scene, settings).image;
  const int n = 16;

  int lit = 0, shadowed = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Seen seen = classify_pixel(scene, towards_sun, x, y);
      if (seen == Seen::Other) continue;
      (seen == Seen::LitFloor ? lit : shadowed) += 1;
      for (int c = 0; c < 3; ++c) {
        const double exact =
            seen == Seen::LitFloor ? kFloorRho * kInvPi * sun.irradiance[c] * towards_sun.y : 0.0;
        const double mean = image.at(x, y, c), m2 = image.at(x, y, 3 + c);
        // Every sample of such a pixel is the same number (the light is a delta, the BSDF
        // sample escapes into black): the standard error is 0 up to rounding.
        const double standard_error = std::sqrt(std::max(0.0, m2 - mean * mean) / (n - 1));
        EXPECT_NEAR(mean, exact, 3 * standard_error + 1e-5 * exact + 1e-7)
            << "pixel " << x << "," << y << " channel " << c;
      }
    }
  // Most of the picture is lit floor; the shadow (wholly inside) covers over 100 pixels.
  EXPECT_GT(lit, image.width * image.height / 2);
  EXPECT_GT(shadowed, 100);
  std::printf("lit floor %d pixels, shadow %d\n", lit, shadowed);
}

}  // namespace
}  // namespace darkroom::testing
