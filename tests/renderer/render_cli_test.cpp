// The render executable end to end: options, the EXR it writes, one-line errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/image_io.h"
#include "common/partial_render.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class RenderCliTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::string body = R"(<default name="albedo" value="0.5"/>
  <shape type="sphere"><bsdf type="diffuse"><rgb name="reflectance" value="$albedo"/></bsdf></shape>
  <emitter type="point"><point name="position" x="0" y="3" z="-3"/><rgb name="intensity" value="10"/></emitter>)";
    write_text(path("s.xml"), scene_xml(16, 12, "0,0,-4", "0,0,0", "0,1,0", 40, body));
  }
  int render(const std::string& args, std::string* output = nullptr) {
    return run_command(bin_path("render") + " " + path("s.xml") + " " + args, output);
  }
};

TEST_F(RenderCliTest, Version) {
  std::string log;
  EXPECT_EQ(run_command(bin_path("render") + " --version", &log), 0) << log;
  EXPECT_NE(log.find("Darkroom render"), std::string::npos) << log;
}

TEST_F(RenderCliTest, WritesAPartialRenderExr) {
  std::string log;
  ASSERT_EQ(render("--spp 3 --sample-offset 5 --seed 9 --max-depth 3 --threads 2 --aov "
                   "albedo,normal -D albedo=0.3 -o " +
                       path("out.exr"),
                   &log),
            0)
      << log;
  ReadOptions options;
  options.all_channels = true;
  Image image = read_image(path("out.exr"), options);
  EXPECT_EQ(image.width, 16);
  EXPECT_EQ(image.height, 12);
  for (const char* c :
       {"R", "G", "B", "moment2.R", "moment2.G", "moment2.B", "albedo.R", "normal.Z"})
    EXPECT_GE(image.channel_index(c), 0) << c;
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(image.attributes, info));
  EXPECT_EQ(info.samples, 3);
  EXPECT_EQ(info.ranges, (std::vector<SampleRange>{{5, 8}}));
  EXPECT_EQ(info.seed, 9u);
  EXPECT_EQ(info.max_depth, 3);
  EXPECT_EQ(info.scene_hash.size(), 16u);
  EXPECT_NEAR(image.at(8, 6, image.channel_index("albedo.R")), 0.3f, 1e-6f);
  // No temporary files left next to the output.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir()))
    files += entry.path().extension() != ".xml";
  EXPECT_EQ(files, 1);
}

TEST_F(RenderCliTest, CropAndTimeLimit) {
  std::string log;
  ASSERT_EQ(render("--spp 100000000 --time-limit 0.5 --crop 2,2,10,8 -o " + path("t.exr"), &log), 0)
      << log;
  ReadOptions options;
  options.all_channels = true;
  Image image = read_image(path("t.exr"), options);
  EXPECT_EQ(image.width, 8);
  EXPECT_EQ(image.height, 6);
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(image.attributes, info));
  EXPECT_GE(info.samples, 1);
  EXPECT_LT(info.samples, 100000000);
}

TEST_F(RenderCliTest, StatsAndEmbreeBenchmarkMode) {
  std::string log;
  ASSERT_EQ(render("--spp 2 --stats -q -o " + path("s.exr"), &log), 0) << log;
  for (const char* key :
       {"scene_load_s", "bvh_build_s", "paths 384\n", "paths_per_s", "rays_per_s"})
    EXPECT_NE(log.find(key), std::string::npos) << key << " in " << log;
  ASSERT_EQ(render("--spp 1 --bench-embree -q", &log), 0) << log;
  EXPECT_NE(log.find("embree_intersect_rays_per_s"), std::string::npos) << log;
  EXPECT_NE(log.find("embree_occluded_rays_per_s"), std::string::npos) << log;
  // -D before the scene takes one value: the scene stays the positional argument.
  EXPECT_EQ(run_command(bin_path("render") + " -D albedo=0.2 -Dunused=1 " + path("s.xml") +
                            " --spp 1 -q -o " + path("d.exr"),
                        &log),
            0)
      << log;
  EXPECT_NE(render("--spp 1", &log), 0);  // no -o outside the benchmark mode
  EXPECT_NE(log.find("-o"), std::string::npos) << log;
}

TEST_F(RenderCliTest, ErrorsAreOneLineAndNonZero) {
  std::string log;
  EXPECT_NE(
      run_command(bin_path("render") + " " + path("missing.xml") + " -o " + path("x.exr"), &log),
      0);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find("missing.xml"), std::string::npos) << log;
  EXPECT_NE(render("--crop 1,2,3 -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("--crop"), std::string::npos) << log;
  EXPECT_NE(render("--crop 0,0,100,100 -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("--crop"), std::string::npos) << log;
  EXPECT_NE(render("-D broken -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("-D broken"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(path("x.exr")));
}

}  // namespace
}  // namespace darkroom::testing
