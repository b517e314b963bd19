// The scene parser: what it reads, and that every user error names file and line.
#include <gtest/gtest.h>

#include <cmath>

#include "common/error.h"
#include "common/image_io.h"
#include "renderer/color.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class ParserTest : public TempDirTest {
 protected:
  // The UserError message of loading text as a scene (empty when it loads).
  std::string error_of(const std::string& text,
                       const std::map<std::string, std::string>& defines = {}) {
    write_text(path("s.xml"), text);
    return load_error(path("s.xml"), defines);
  }
};

TEST_F(ParserTest, MalformedXmlNamesFileAndLine) {
  std::string e =
      error_of("<scene version=\"0.6.0\">\n  <shape type=\"sphere\">\n  </shap>\n</scene>\n");
  EXPECT_NE(e.find(path("s.xml") + ":3:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed XML"), std::string::npos) << e;
}

TEST_F(ParserTest, BadNumberMissingMeshUnknownTypesAndUndefinedParameters) {
  std::string e = error_of(
      "<scene>\n<shape type=\"sphere\">\n<float name=\"radius\" "
      "value=\"1.x\"/>\n</shape>\n</scene>");
  EXPECT_NE(e.find("s.xml:3: '1.x' is not a number"), std::string::npos) << e;
  e = error_of(
      "<scene>\n\n<shape type=\"obj\"><string name=\"filename\" "
      "value=\"nope.obj\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("nope.obj"), std::string::npos) << e;
  e = error_of("<scene>\n<bsdf type=\"hair\" id=\"x\"/></scene>");
  EXPECT_NE(e.find("s.xml:2: bsdf type 'hair' is not supported"), std::string::npos) << e;
  e = error_of("<scene>\n<emitter type=\"sunsky\"/></scene>");
  EXPECT_NE(e.find("s.xml:2: emitter 'sunsky' is not supported"), std::string::npos) << e;
  e = error_of(
      "<scene>\n<shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:2: parameter '$r' is not defined"), std::string::npos) << e;
  e = error_of("<scene>\n<shape type=\"sphere\"><ref id=\"missing\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:2:"), std::string::npos) << e;
  e = error_of(
      "<scene><shape type=\"sphere\">\n<rgb name=\"radius\" value=\"1,2\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:2:"), std::string::npos) << e;
  e = error_of(
      "<scene><shape type=\"sphere\">\n<string name=\"radius\" value=\"1\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:2: parameter 'radius' must be a <float>"), std::string::npos) << e;
}

TEST_F(ParserTest, UnknownParametersAndApproximationsAreWarningsWithLines) {
  write_text(path("s.xml"), R"(<scene>
  <sensor type="perspective">
    <sampler type="ldsampler"><integer name="sampleCount" value="8"/></sampler>
    <film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/>
      <rfilter type="gaussian"><float name="radius" value="3"/></rfilter></film>
  </sensor>
  <shape type="sphere">
    <float name="wobble" value="2"/>
  </shape>
</scene>)");
  Scene scene = load_scene(path("s.xml"));
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_NE(all.find("s.xml:3: sampler 'ldsampler' rendered with Owen-scrambled Sobol"), std::string::npos)
      << all;
  // gaussian is read (pixel_filter_test.cpp); a parameter it does not have is reported.
  EXPECT_NE(all.find("s.xml:5: rfilter 'gaussian': parameter 'radius' is not supported"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("s.xml:8: shape 'sphere': parameter 'wobble' is not supported"),
            std::string::npos)
      << all;
  EXPECT_EQ(scene.sample_count, 8);
}

TEST_F(ParserTest, DefaultsDefinesIncludesAndReferences) {
  write_text(
      path("inc.xml"),
      R"(<scene><bsdf type="diffuse" id="mat"><rgb name="reflectance" value="$albedo"/></bsdf></scene>)");
  std::string main = R"(<scene>
  <default name="albedo" value="0.25"/>
  <default name="spp" value="3"/>
  <include filename="inc.xml"/>
  <sensor type="perspective"><sampler type="independent"><integer name="sampleCount" value="$spp"/></sampler></sensor>
  <shape type="sphere"><ref id="mat"/></shape>
</scene>)";
  write_text(path("s.xml"), main);
  Scene a = load_scene(path("s.xml"));
  EXPECT_EQ(a.sample_count, 3);
  ASSERT_EQ(a.shapes.size(), 1u);
  const auto& bsdf = std::get<DiffuseBsdf>(a.bsdfs[a.shapes[0].bsdf].model);
  EXPECT_FLOAT_EQ(std::get<ConstantTexture>(bsdf.reflectance).value.x, 0.25f);
  Scene b = load_scene(path("s.xml"), {{"albedo", "0.5"}, {"spp", "7"}});
  EXPECT_EQ(b.sample_count, 7);
  EXPECT_FLOAT_EQ(
      std::get<ConstantTexture>(std::get<DiffuseBsdf>(b.bsdfs[b.shapes[0].bsdf].model).reflectance)
          .value.x,
      0.5f);
  // The hash covers the -D values and the included file.
  EXPECT_NE(a.hash, b.hash);
  EXPECT_EQ(a.hash, load_scene(path("s.xml")).hash);
  write_text(
      path("inc.xml"),
      R"(<scene><bsdf type="diffuse" id="mat"><rgb name="reflectance" value="0.9"/></bsdf></scene>)");
  EXPECT_NE(a.hash, load_scene(path("s.xml")).hash);
}

TEST_F(ParserTest, ColoursAndSpectra) {
  EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404f, 1e-4f);
  // A constant spectrum is grey; a spectrum of only long wavelengths is red.
  Color grey = spectrum_to_rgb({{400, 0.6f}, {700, 0.6f}});
  EXPECT_NEAR(grey.x, grey.y, 0.03f);
  EXPECT_NEAR(grey.z, grey.y, 0.03f);
  Color red = spectrum_to_rgb({{360, 0}, {599, 0}, {600, 1}, {830, 1}});
  EXPECT_GT(red.x, 4 * std::max(red.y, red.z));
  write_text(path("s.xml"), R"(<scene><shape type="sphere"><bsdf type="diffuse">
    <spectrum name="reflectance" value="0.3"/></bsdf></shape>
    <shape type="sphere"><bsdf type="diffuse"><srgb name="reflectance" value="#808080"/></bsdf></shape></scene>)");
  Scene scene = load_scene(path("s.xml"));
  EXPECT_FLOAT_EQ(
      std::get<ConstantTexture>(std::get<DiffuseBsdf>(scene.bsdfs[0].model).reflectance).value.y,
      0.3f);
  EXPECT_NEAR(
      std::get<ConstantTexture>(std::get<DiffuseBsdf>(scene.bsdfs[1].model).reflectance).value.y,
      0.2158f, 1e-3f);
}

TEST_F(ParserTest, CameraFollowsMitsubaConventions) {
  // A small bright sphere at world +x, camera looking down +z with up +y: Mitsuba puts +x on
  // the image's left. fovAxis y = 30 deg on a 2:1 film gives the matching horizontal extent.
  std::string body =
      R"(<shape type="sphere"><point name="center" x="1" y="0" z="5"/><float name="radius" value="0.3"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>)";
  write_text(path("s.xml"), scene_xml(32, 16, "0,0,0", "0,0,1", "0,1,0", 30, body));
  Scene scene = load_scene(path("s.xml"));
  EXPECT_NEAR(scene.camera.tan_half_x, std::tan(15 * kPi / 180), 1e-6);  // fovAxis x default
  RenderSettings settings;
  settings.spp = 4;
  Image image = render_scene(scene, settings).image;
  double left = 0, right = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) (x < 16 ? left : right) += image.at(x, y, 0);
  EXPECT_GT(left, 0);
  EXPECT_EQ(right, 0);
}

TEST_F(ParserTest, VersionSelectsHowParameterNamesAreRead) {
  // One scene in both spellings: 0.6's camelCase and Mitsuba 3's snake_case give the same scene.
  const std::string body = R"(
  <integrator type="path"><integer name="{}" value="3"/></integrator>
  <sensor type="perspective"><float name="fov" value="40"/><string name="{}" value="y"/>
    <sampler type="independent"><integer name="{}" value="7"/></sampler></sensor>
  <shape type="sphere"><transform name="{}"><translate x="2"/></transform>
    <boolean name="{}" value="true"/></shape>
</scene>)";
  auto scene_in = [&](const std::string& version, const std::vector<std::string>& names) {
    write_text(path("s.xml"), fmt::format("<scene version=\"{}\">", version) +
                                  fmt::format(fmt::runtime(body), names[0], names[1], names[2],
                                              names[3], names[4]));
    return load_scene(path("s.xml"));
  };
  const std::vector<std::string> camel = {"maxDepth", "fovAxis", "sampleCount", "toWorld",
                                          "flipNormals"};
  const std::vector<std::string> snake = {"max_depth", "fov_axis", "sample_count", "to_world",
                                          "flip_normals"};
  for (const auto& [version, names] :
       std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"0.6.0", camel}, {"3.0.0", snake}, {"2.1.0", snake}}) {
    Scene scene = scene_in(version, names);
    EXPECT_EQ(scene.max_depth, 3) << version;
    EXPECT_EQ(scene.sample_count, 7) << version;
    EXPECT_NEAR(scene.camera.tan_half_y, std::tan(20 * kPi / 180), 1e-6) << version;
    EXPECT_NEAR(std::get<Sphere>(scene.shapes[0].geometry).center.x, 2, 1e-6) << version;
    EXPECT_TRUE(scene.shapes[0].flip_normals) << version;
    EXPECT_TRUE(scene.warnings.empty()) << version << ": " << scene.warnings[0];
  }
  // A 0.6 name in a Mitsuba 3 file is not silently read: it is reported, as written, with its line.
  Scene scene = scene_in("3.0.0", camel);
  EXPECT_EQ(scene.max_depth, -1);
  ASSERT_FALSE(scene.warnings.empty());
  EXPECT_NE(scene.warnings[0].find("s.xml:2:"), std::string::npos) << scene.warnings[0];
  EXPECT_NE(scene.warnings[0].find("'maxDepth'"), std::string::npos) << scene.warnings[0];
  EXPECT_NE(error_of("<scene version=\"4.0.0\"/>").find("newer than Mitsuba 3"), std::string::npos);
  EXPECT_NE(error_of("<scene version=\"x\"/>").find("not a version number"), std::string::npos);
}

TEST_F(ParserTest, TransformsRotateCounterClockwise) {
  // rotate 90 deg about z maps +x to +y (right-handed, as Mitsuba).
  write_text(path("s.xml"), R"(<scene><shape type="sphere"><transform name="toWorld">
    <translate x="1"/><rotate z="1" angle="90"/></transform></shape></scene>)");
  Scene scene = load_scene(path("s.xml"));
  const auto& s = std::get<Sphere>(scene.shapes[0].geometry);
  EXPECT_NEAR(s.center.x, 0, 1e-6);
  EXPECT_NEAR(s.center.y, 1, 1e-6);
}

TEST_F(ParserTest, PlyMeshesAsciiAndBinary) {
  write_text(
      path("a.ply"),
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n";
  std::string binary = header;
  float v[9] = {0, 0, 0, 2, 0, 0, 0, 2, 0};
  binary.append(reinterpret_cast<const char*>(v), sizeof(v));
  binary.push_back(char(3));
  std::uint32_t idx[3] = {0, 1, 2};
  binary.append(reinterpret_cast<const char*>(idx), sizeof(idx));
  write_text(path("b.ply"), binary);
  write_text(path("s.xml"),
             R"(<scene><shape type="ply"><string name="filename" value="a.ply"/></shape>
    <shape type="ply"><string name="filename" value="b.ply"/></shape></scene>)");
  Scene scene = load_scene(path("s.xml"));
  EXPECT_NEAR(shape_area(scene.shapes[0]), 1.0f, 1e-6f);
  EXPECT_NEAR(shape_area(scene.shapes[1]), 2.0f, 1e-6f);
  write_text(path("b.ply"), header + "xx");
  EXPECT_NE(
      error_of(
          R"(<scene><shape type="ply"><string name="filename" value="b.ply"/></shape></scene>)")
          .find("truncated"),
      std::string::npos);
}

TEST_F(ParserTest, CheckerboardAndBitmapTextures) {
  // A diffuse rectangle exactly filling the view under background radiance 1 reflects exactly
  // its albedo at every point, so pixels show the texture itself.
  auto render_rectangle = [&](const std::string& texture) {
    std::string body =
        "<shape type=\"rectangle\"><bsdf type=\"diffuse\">" + texture +
        "</bsdf></shape><background><rgb name=\"radiance\" value=\"1\"/></background>";
    // fov 2 atan(1/4) = 28.0725 deg at distance 4: the square [-1, 1]^2 fills the film.
    write_text(path("s.xml"), scene_xml(8, 8, "0,0,4", "0,0,0", "0,1,0", 28.0725f, body, 2));
    RenderSettings settings;
    settings.spp = 64;
    // BSDF sampling alone: cosine sampling under a constant background gives every sample the
    // albedo exactly (light sampling the background would add noise, not change the mean).
    settings.strategy = LightStrategy::BsdfOnly;
    return render_scene(load_scene(path("s.xml")), settings).image;
  };
  Image checker = render_rectangle(R"(<texture type="checkerboard" name="reflectance">
      <rgb name="color0" value="0.8"/><rgb name="color1" value="0.2"/>
      <float name="uscale" value="2"/><float name="vscale" value="2"/></texture>)");
  // 2 x 2 checks over 8 x 8 pixels: each pixel lies in one check.
  EXPECT_NEAR(checker.at(1, 1, 0), checker.at(6, 6, 0), 1e-6f);
  EXPECT_NEAR(checker.at(1, 6, 0), checker.at(6, 1, 0), 1e-6f);
  EXPECT_NEAR(checker.at(1, 1, 0) + checker.at(1, 6, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(std::fabs(checker.at(1, 1, 0) - checker.at(1, 6, 0)), 0.6f, 1e-6f);

  // A 2 x 2 linear EXR: bilinear lookups with wrap-around keep the texel mean over the tile.
  Image texels = Image::rgb(2, 2);
  const float values[4] = {0.1f, 0.3f, 0.5f, 0.9f};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) texels.pixels[3 * i + c] = values[i] * (c + 1) / 3.0f;
  write_image(path("tex.exr"), texels);
  Image bitmap = render_rectangle(
      R"(<texture type="bitmap" name="reflectance"><string name="filename" value="tex.exr"/></texture>)");
  for (int c = 0; c < 3; ++c) {
    ChannelStats s = channel_stats(bitmap, c);
    EXPECT_NEAR(s.mean, 0.45 * (c + 1) / 3.0, 4 * s.standard_error + 1e-5) << c;
  }
  std::string e = error_of(R"(<scene><shape type="rectangle"><bsdf type="diffuse">
    <texture type="bitmap" name="reflectance"><string name="filename" value="none.png"/></texture></bsdf></shape></scene>)");
  EXPECT_NE(e.find("s.xml:2: texture file"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
