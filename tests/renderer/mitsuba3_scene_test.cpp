// scenes/mitsuba3_features.xml, our Mitsuba 3 scene that uses every element render reads: it
// loads without a single warning, every shape type arrives, and it renders a finite image.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

const std::string kScene = DARKROOM_SOURCE_DIR "/scenes/mitsuba3_features.xml";

TEST(Mitsuba3SceneTest, EveryElementLoadsWithoutWarnings) {
  // Confined to the scenes folder, as an untrusted scene would be.
  const Scene scene = load_scene(kScene, {{"resx", "40"}, {"resy", "30"}},
                                 DARKROOM_SOURCE_DIR "/scenes");
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_TRUE(scene.warnings.empty()) << all;
  // disk, rectangle, sphere, cylinder, cube, obj, ply, serialized, 2 instances x 2 shapes
  ASSERT_EQ(scene.shapes.size(), 12u);
  int disks = 0, cylinders = 0, spheres = 0, meshes = 0, emissive = 0;
  for (const Shape& shape : scene.shapes) {
    disks += std::holds_alternative<Disk>(shape.geometry);
    cylinders += std::holds_alternative<Cylinder>(shape.geometry);
    spheres += std::holds_alternative<Sphere>(shape.geometry);
    meshes += std::holds_alternative<TriangleMesh>(shape.geometry);
    emissive += shape.emissive();
  }
  EXPECT_EQ(disks, 1);
  EXPECT_EQ(cylinders, 1);
  EXPECT_EQ(spheres, 3);
  EXPECT_EQ(meshes, 7);
  EXPECT_EQ(emissive, 1);
  EXPECT_EQ(scene.point_lights.size(), 1u);
  EXPECT_EQ(scene.max_depth, 6);
  EXPECT_EQ(scene.integrator.rr_depth, 4);
  EXPECT_EQ(scene.sample_count, 16);
  EXPECT_EQ(scene.camera.width, 40);
  EXPECT_FLOAT_EQ(scene.camera.near_clip, 0.1f);
  EXPECT_FLOAT_EQ(scene.camera.principal_point_offset.y, 0.02f);
}

TEST(Mitsuba3SceneTest, RendersAFiniteLitImage) {
  const Scene scene = load_scene(kScene, {{"resx", "40"}, {"resy", "30"}});
  RenderSettings settings;
  settings.spp = 4;
  const Image image = render_scene(scene, settings).image;
  double sum = 0;
  int lit = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const float v = image.at(x, y, 1);
      ASSERT_TRUE(std::isfinite(v));
      sum += v;
      lit += v > 0;
    }
  EXPECT_GT(sum, 0);
  EXPECT_EQ(lit, 40 * 30);  // the sky lights every pixel a little
}

}  // namespace
}  // namespace darkroom::testing
