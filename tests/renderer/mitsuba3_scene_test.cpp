// scenes/mitsuba3_features.xml, our Mitsuba 3 scene that uses every element render reads: it
// loads without a single warning, every shape type arrives, and it renders a finite image.
// Also every scene of ours in scenes/*.xml: loads at its defaults without a warning and renders
// a small crop finite.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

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
  for (Shape shape : scene.shapes) {
    if (const auto* placed = std::get_if<InstancedShape>(&shape.geometry)) {
      const Instance& instance = scene.instances[placed->instance];
      shape.geometry = scene.shape_groups[instance.group].shapes[placed->member].geometry;
    }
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

// Every scene file directly in scenes/ (the folders beside them hold their includes and meshes),
// so that a scene added later is covered without touching this test.
std::vector<std::string> our_scenes() {
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(DARKROOM_SOURCE_DIR "/scenes"))
    if (entry.is_regular_file() && entry.path().extension() == ".xml")
      paths.push_back(entry.path().string());
  std::sort(paths.begin(), paths.end());
  return paths;
}

TEST(OurScenesTest, EveryScenesXmlLoadsWithoutWarningsAndRendersACropFinite) {
  const std::vector<std::string> paths = our_scenes();
  for (const char* name : {"cornell_box.xml", "mitsuba3_features.xml", "tennis_court.xml",
                           "veach_mis.xml"})
    EXPECT_NE(std::find(paths.begin(), paths.end(),
                        std::string(DARKROOM_SOURCE_DIR "/scenes/") + name),
              paths.end())
        << name;
  for (const std::string& path : paths) {
    SCOPED_TRACE(path);
    // At its own defaults (no -D), confined to the scenes folder as an untrusted scene would be.
    const Scene scene = load_scene(path, {}, DARKROOM_SOURCE_DIR "/scenes");
    std::string all;
    for (const std::string& w : scene.warnings) all += w + "\n";
    EXPECT_TRUE(scene.warnings.empty()) << all;

    // An 8 x 8 crop at the film's centre, 2 samples a pixel.
    RenderSettings settings;
    settings.spp = 2;
    const int w = std::min(8, scene.camera.width), h = std::min(8, scene.camera.height);
    settings.crop = Window{(scene.camera.width - w) / 2, (scene.camera.height - h) / 2, w, h};
    const RenderOutput out = render_scene(scene, settings);
    EXPECT_EQ(out.stats.non_finite, 0);
    ASSERT_EQ(out.image.width, w);
    ASSERT_EQ(out.image.height, h);
    double sum = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          const float v = out.image.at(x, y, c);
          ASSERT_TRUE(std::isfinite(v)) << x << "," << y << "," << c;
          EXPECT_GE(v, 0.0f);
          sum += v;
        }
    EXPECT_GT(sum, 0) << "the centre of the view is lit";
  }
}

}  // namespace
}  // namespace darkroom::testing
