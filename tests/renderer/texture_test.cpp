// Textures with Mitsuba's meaning: bitmap orientation (uv (0, 0) = the image's top-left corner),
// filter_type nearest / bilinear, wrap_mode repeat / mirror / clamp, to_uv, raw (no sRGB
// decoding); the checkerboard's half-unit checks in both dialects. Texture files are written here.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/image_io.h"
#include "renderer/color.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class TextureTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    // 2 x 2, row 0 on top: a = top-left, b = top-right, c = bottom-left, d = bottom-right.
    Image image = Image::rgb(2, 2);
    const float values[4] = {1, 2, 3, 4};
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) image.pixels[3 * i + k] = values[i];
    write_image(path("abcd.exr"), image);
  }
  // The reflectance texture of a rectangle's diffuse BSDF, read from a scene of this version.
  Texture texture(const std::string& xml, const std::string& version = "3.0.0") {
    write_text(path("t.xml"), fmt::format(R"(<scene version="{}"><shape type="rectangle"><bsdf type="diffuse">
{}
</bsdf></shape></scene>)",
                                          version, xml));
    Scene scene = load_scene(path("t.xml"));
    return std::get<DiffuseBsdf>(scene.bsdfs[scene.shapes[0].bsdf].model).reflectance;
  }
  Texture bitmap(const std::string& parameters) {
    return texture(R"(<texture type="bitmap" name="reflectance"><string name="filename" value="abcd.exr"/>)" +
                   parameters + "</texture>");
  }
  std::string error_of(const std::string& xml) {
    try {
      texture(xml);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "no error";
  }
};

float at(const Texture& t, float u, float v) { return eval_texture(t, V2f(u, v)).x; }

TEST_F(TextureTest, BitmapUvZeroIsTheTopLeftCorner) {
  Texture t = bitmap("");
  EXPECT_FLOAT_EQ(at(t, 0.25f, 0.25f), 1);  // texel centres: exact
  EXPECT_FLOAT_EQ(at(t, 0.75f, 0.25f), 2);
  EXPECT_FLOAT_EQ(at(t, 0.25f, 0.75f), 3);
  EXPECT_FLOAT_EQ(at(t, 0.75f, 0.75f), 4);
  EXPECT_FLOAT_EQ(at(t, 0.5f, 0.25f), 1.5f);  // bilinear half way
  EXPECT_FLOAT_EQ(at(t, 0.5f, 0.5f), 2.5f);
}

TEST_F(TextureTest, NearestFilterAndTheThreeWrapModes) {
  Texture nearest = bitmap(R"(<string name="filter_type" value="nearest"/>)");
  EXPECT_FLOAT_EQ(at(nearest, 0.45f, 0.3f), 1);
  EXPECT_FLOAT_EQ(at(nearest, 0.55f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(nearest, 0.55f, 0.7f), 4);
  // Outside [0, 1): u = 1.3 lies in texel 2 of the repeated row (b), of the mirrored one (a at
  // 1.3: the second copy runs b, a) and clamps to b; u = -0.3 gives b, a, a.
  auto mode = [&](const char* wrap) {
    return bitmap(fmt::format(R"(<string name="filter_type" value="nearest"/><string name="wrap_mode" value="{}"/>)", wrap));
  };
  Texture repeat = mode("repeat"), mirror = mode("mirror"), clamp = mode("clamp");
  EXPECT_FLOAT_EQ(at(repeat, 1.3f, 0.3f), 1);
  EXPECT_FLOAT_EQ(at(repeat, 1.7f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(mirror, 1.3f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(mirror, 1.7f, 0.3f), 1);
  EXPECT_FLOAT_EQ(at(clamp, 1.3f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(clamp, 1.7f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(repeat, -0.3f, 0.3f), 2);
  EXPECT_FLOAT_EQ(at(mirror, -0.3f, 0.3f), 1);
  EXPECT_FLOAT_EQ(at(clamp, -0.3f, 0.3f), 1);
  EXPECT_FLOAT_EQ(at(mirror, 0.3f, -0.3f), 1);  // mirrored rows too
  EXPECT_FLOAT_EQ(at(repeat, 0.3f, -0.3f), 3);
  // Bilinear at the left edge (x = -1/2 texel): repeat blends with the far column, the others
  // hold the edge texel.
  EXPECT_FLOAT_EQ(at(bitmap(""), 0.0f, 0.25f), 1.5f);
  EXPECT_FLOAT_EQ(at(bitmap(R"(<string name="wrap_mode" value="clamp"/>)"), 0.0f, 0.25f), 1);
  EXPECT_FLOAT_EQ(at(bitmap(R"(<string name="wrap_mode" value="mirror"/>)"), 0.0f, 0.25f), 1);
}

TEST_F(TextureTest, ToUvTransformsTheCoordinatesFirst) {
  Texture plain = bitmap("");
  Texture scaled = bitmap(R"(<transform name="to_uv"><scale x="2" y="0.5"/></transform>)");
  Texture moved = bitmap(R"(<transform name="to_uv"><translate x="0.5"/></transform>)");
  for (float u : {0.1f, 0.3f, 0.45f})
    for (float v : {0.2f, 0.6f, 0.9f}) {
      EXPECT_FLOAT_EQ(at(scaled, u, v), at(plain, 2 * u, 0.5f * v)) << u << " " << v;
      EXPECT_FLOAT_EQ(at(moved, u, v), at(plain, u + 0.5f, v)) << u << " " << v;
    }
  // 0.6's uscale/uoffset (read in 0.6 files only) mean the same: uv * scale + offset.
  Texture legacy = texture(R"(<texture type="bitmap" name="reflectance"><string name="filename" value="abcd.exr"/>
      <float name="uscale" value="2"/><float name="voffset" value="0.5"/></texture>)",
                           "0.6.0");
  EXPECT_FLOAT_EQ(at(legacy, 0.3f, 0.2f), at(plain, 0.6f, 0.7f));
}

TEST_F(TextureTest, RawKeepsEightBitValuesUndecoded) {
  Image image = Image::rgb(2, 2);
  for (float& v : image.pixels) v = 0.5f;
  write_image(path("grey.png"), image);
  auto grey = [&](const std::string& raw) {
    return at(texture(R"(<texture type="bitmap" name="reflectance"><string name="filename" value="grey.png"/>)" +
                      raw + "</texture>"),
              0.5f, 0.5f);
  };
  EXPECT_NEAR(grey(""), srgb_to_linear(128 / 255.0f), 1e-5f);
  EXPECT_NEAR(grey(R"(<boolean name="raw" value="true"/>)"), 128 / 255.0f, 1e-5f);
}

TEST_F(TextureTest, CheckerboardHalfUnitChecksInBothDialects) {
  const std::string colours = R"(<rgb name="color0" value="1"/><rgb name="color1" value="0"/>)";
  Texture c3 = texture(R"(<texture type="checkerboard" name="reflectance">)" + colours + "</texture>");
  EXPECT_EQ(at(c3, 0.25f, 0.25f), 1);  // both fractions <= 1/2: color0
  EXPECT_EQ(at(c3, 0.75f, 0.25f), 0);
  EXPECT_EQ(at(c3, 0.25f, 0.75f), 0);
  EXPECT_EQ(at(c3, 0.75f, 0.75f), 1);
  EXPECT_EQ(at(c3, 1.25f, 2.25f), 1);  // period 1
  EXPECT_EQ(at(c3, -0.25f, 0.25f), 0);  // floor: -0.25 lies in an upper half
  Texture scaled = texture(R"(<texture type="checkerboard" name="reflectance">)" + colours +
                           R"(<transform name="to_uv"><scale x="2" y="2"/></transform></texture>)");
  EXPECT_EQ(at(scaled, 0.3f, 0.1f), 0);  // (0.6, 0.2)
  EXPECT_EQ(at(scaled, 0.3f, 0.3f), 1);  // (0.6, 0.6)
  // Mitsuba 0.6 truncated: the checks either side of u = 0 are one colour.
  Texture c06 = texture(R"(<texture type="checkerboard" name="reflectance">)" + colours + "</texture>", "0.6.0");
  EXPECT_EQ(at(c06, 0.25f, 0.25f), 1);
  EXPECT_EQ(at(c06, 0.75f, 0.25f), 0);
  EXPECT_EQ(at(c06, -0.25f, 0.25f), 1);
  EXPECT_EQ(at(c06, -0.75f, 0.25f), 0);
}

TEST_F(TextureTest, UnknownModesAreLocatedErrors) {
  std::string e = error_of(R"(<texture type="bitmap" name="reflectance"><string name="filename" value="abcd.exr"/>
    <string name="filter_type" value="cubic"/></texture>)");
  EXPECT_NE(e.find("t.xml:2: filter_type 'cubic'"), std::string::npos) << e;
  e = error_of(R"(<texture type="bitmap" name="reflectance"><string name="filename" value="abcd.exr"/>
    <string name="wrap_mode" value="bounce"/></texture>)");
  EXPECT_NE(e.find("t.xml:2: wrap_mode 'bounce'"), std::string::npos) << e;
  e = error_of(R"(<texture type="checkerboard" name="reflectance"><texture type="bitmap" name="color0">
    <string name="filename" value="abcd.exr"/></texture></texture>)");
  EXPECT_NE(e.find("t.xml:2: checkerboard 'color0' as a texture"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
