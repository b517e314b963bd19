// Mitsuba's envmap emitter: its latitude-longitude convention (a map with one bright texel shows
// it where Mitsuba 3 puts it, also through to_world), its sampling (pdf consistent, integrating
// to 1) and a furnace-style analytic check: a diffuse plane under a map lit mostly by one "sun"
// texel, for every light strategy. Test maps are small EXRs written here.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "common/image_io.h"
#include "renderer/color.h"
#include "renderer/lights.h"
#include "renderer/rng.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPiD = 3.14159265358979323846;

class EnvmapTest : public TempDirTest {
 protected:
  // A w x h map, texel (i, j) = value(i, j), as a float EXR.
  template <typename F>
  void write_map(const std::string& name, int w, int h, F value) {
    Image image = Image::rgb(w, h);
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        Color c = value(i, j);
        for (int k = 0; k < 3; ++k) image.at(i, j, k) = c[k];
      }
    write_image(path(name), image);
  }
  // Radiance the centre pixel of a 3x3, 0.01-degree camera at the origin sees along `dir`.
  double seen_along(const V3f& dir, const std::string& emitter, bool mitsuba3 = true) {
    std::string target = fmt::format("{},{},{}", dir.x, dir.y, dir.z);
    const char* up = std::fabs(dir.y) > 0.9f ? "1,0,0" : "0,1,0";
    write_text(path("look.xml"), scene_xml(3, 3, "0,0,0", target, up, 0.01f, emitter, 1, mitsuba3));
    RenderSettings settings;
    settings.spp = 4;
    settings.crop = Window{1, 1, 1, 1};
    return channel_stats(render_scene(load_scene(path("look.xml")), settings).image, 0).mean;
  }
};

// Mitsuba's direction of texel (i, j) of a w x h map, written out independently of the
// renderer: u = (i + 1/2) / w, v = j / (h - 1) (Mitsuba 3) or (j + 1/2) / h (0.6);
// d = (sin phi sin theta, cos theta, -cos phi sin theta) with phi = 2 pi u, theta = pi v.
V3f mitsuba_texel_direction(int i, int j, int w, int h, bool mitsuba3 = true) {
  double phi = 2 * kPiD * (i + 0.5) / w, theta = mitsuba3 ? kPiD * j / (h - 1) : kPiD * (j + 0.5) / h;
  return V3f(float(std::sin(phi) * std::sin(theta)), float(std::cos(theta)),
             float(-std::cos(phi) * std::sin(theta)));
}

TEST_F(EnvmapTest, DirectionsOfTheLatLongConvention) {
  auto close = [](const V3f& a, const V3f& b) { return (a - b).length() < 1e-6f; };
  EXPECT_TRUE(close(envmap_uv_to_direction(V2f(0, 0.5f)), V3f(0, 0, -1)));
  EXPECT_TRUE(close(envmap_uv_to_direction(V2f(0.25f, 0.5f)), V3f(1, 0, 0)));
  EXPECT_TRUE(close(envmap_uv_to_direction(V2f(0.5f, 0.5f)), V3f(0, 0, 1)));
  EXPECT_TRUE(close(envmap_uv_to_direction(V2f(0.75f, 0.5f)), V3f(-1, 0, 0)));
  EXPECT_TRUE(close(envmap_uv_to_direction(V2f(0.3f, 0)), V3f(0, 1, 0)));
  Rng rng(5, 0, 0);
  for (int k = 0; k < 1000; ++k) {
    V2f uv(rng.next_float(), 0.001f + 0.998f * rng.next_float());
    V2f back = envmap_direction_to_uv(envmap_uv_to_direction(uv));
    EXPECT_NEAR(back.x, uv.x, 1e-4f);
    EXPECT_NEAR(back.y, uv.y, 1e-4f);
  }
}

TEST_F(EnvmapTest, OneBrightTexelAppearsWhereMitsubaPutsIt) {
  const int w = 8, h = 5, bi = 2, bj = 1;
  write_map("sun.exr", w, h, [&](int i, int j) { return Color(i == bi && j == bj ? 100.0f : 0.0f); });
  const std::string emitter = R"(<emitter type="envmap"><string name="filename" value="sun.exr"/>
      <float name="scale" value="2"/></emitter>)";
  V3f d = mitsuba_texel_direction(bi, bj, w, h);
  EXPECT_NEAR(seen_along(d, emitter), 200.0, 0.5);
  EXPECT_NEAR(seen_along(-d, emitter), 0.0, 1e-6);
  // The neighbouring texels' directions see (almost) nothing: the bright one is not a column or
  // a row off. (Not exactly 0: the pixel's footprint reaches onto the bilinear slope.)
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi + 1, bj, w, h), emitter), 0.0, 0.05);
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi - 1, bj, w, h), emitter), 0.0, 0.05);
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi, bj + 1, w, h), emitter), 0.0, 0.05);
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi, bj - 1, w, h), emitter), 0.0, 0.05);
  // to_world rotates the map: 90 degrees about +y takes local (x, y, z) to world (z, y, -x).
  const std::string rotated = R"(<emitter type="envmap"><string name="filename" value="sun.exr"/>
      <transform name="to_world"><rotate y="1" angle="90"/></transform></emitter>)";
  EXPECT_NEAR(seen_along(V3f(d.z, d.y, -d.x), rotated), 100.0, 0.25);
  EXPECT_NEAR(seen_along(d, rotated), 0.0, 0.05);
  // A 0.6 file: Mitsuba 0.6's rows at (j + 1/2) / h; the Mitsuba 3 direction is off the peak.
  V3f d06 = mitsuba_texel_direction(bi, bj, w, h, false);
  EXPECT_NEAR(seen_along(d06, emitter, false), 200.0, 0.5);
  EXPECT_LT(seen_along(d, emitter, false), 150.0);
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi, bj + 1, w, h, false), emitter, false), 0.0, 0.05);
  EXPECT_NEAR(seen_along(mitsuba_texel_direction(bi + 1, bj, w, h, false), emitter, false), 0.0, 0.05);
}

TEST_F(EnvmapTest, SamplingPdfIsConsistentAndIntegratesToOne) {
  const int w = 16, h = 9;
  write_map("map.exr", w, h, [&](int i, int j) {
    return Color(0.1f + float((i * 7 + j * 3) % 5), 0.5f, i == 3 && j == 2 ? 500.0f : 0.2f);
  });
  for (bool mitsuba3 : {true, false}) {
  write_text(path("s.xml"), scene_xml(2, 2, "0,0,0", "0,0,1", "0,1,0", 30,
                                      R"(<emitter type="envmap"><string name="filename" value="map.exr"/>
        <transform name="to_world"><rotate x="1" angle="30"/></transform></emitter>)", -1, mitsuba3));
  Scene scene = load_scene(path("s.xml"));
  ASSERT_TRUE(scene.envmap);
  EXPECT_EQ(scene.envmap->centred_rows, !mitsuba3);
  const EnvironmentMap& map = *scene.envmap;
  Rng rng(9, 0, 0);
  // E[pdf / uniform pdf] over uniform directions = integral of pdf over the sphere = 1.
  double sum = 0, sum2 = 0;
  const int n = 400000;
  for (int k = 0; k < n; ++k) {
    double z = 1 - 2 * rng.next_float(), phi = 2 * kPiD * rng.next_float();
    double r = std::sqrt(std::max(0.0, 1 - z * z));
    double x = 4 * kPiD * envmap_pdf(map, V3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
    sum += x;
    sum2 += x * x;
  }
  double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
  fmt::print("integral of the env-map pdf: {:.5f} +- {:.5f}\n", mean, se);
  EXPECT_NEAR(mean, 1.0, 4 * se);
  for (int k = 0; k < 2000; ++k) {
    EnvmapSample s = sample_envmap(map, V2f(rng.next_float(), rng.next_float()));
    if (s.pdf == 0) continue;
    EXPECT_NEAR(envmap_pdf(map, s.direction), s.pdf, 2e-3f * s.pdf);
    Color l = envmap_radiance(map, s.direction);
    EXPECT_NEAR(l.x, s.radiance.x, 1e-3f * (1 + l.x));
  }
  }
}

TEST_F(EnvmapTest, LdrMapsAreDecodedFromSrgb) {
  Image image = Image::rgb(4, 3);
  for (float& v : image.pixels) v = 0.5f;
  write_image(path("map.png"), image);
  write_text(path("s.xml"), scene_xml(2, 2, "0,0,0", "0,0,1", "0,1,0", 30,
                                      R"(<emitter type="envmap"><string name="filename" value="map.png"/></emitter>)"));
  Scene scene = load_scene(path("s.xml"));
  EXPECT_NEAR(envmap_radiance(*scene.envmap, V3f(0, 0, 1)).x, srgb_to_linear(128 / 255.0f), 1e-4f);
}

TEST_F(EnvmapTest, ErrorsNameTheFileAndLine) {
  write_map("tiny.exr", 2, 2, [](int, int) { return Color(1); });
  auto error_of = [&](const std::string& emitter) {
    write_text(path("e.xml"), "<scene version=\"3.0.0\">\n" + emitter + "\n</scene>");
    try {
      load_scene(path("e.xml"));
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::string e = error_of(R"(<emitter type="envmap"><string name="filename" value="tiny.exr"/></emitter>)");
  EXPECT_NE(e.find("e.xml:2: environment map"), std::string::npos) << e;
  EXPECT_NE(e.find("2x3"), std::string::npos) << e;
  e = error_of(R"(<emitter type="envmap"><string name="filename" value="none.exr"/></emitter>)");
  EXPECT_NE(e.find("e.xml:2:"), std::string::npos) << e;
  write_map("ok.exr", 4, 3, [](int, int) { return Color(1); });
  e = error_of(R"(<emitter type="envmap"><string name="filename" value="ok.exr"/>
    <transform name="to_world"><scale value="2"/></transform></emitter>)");
  EXPECT_NE(e.find("e.xml:2: envmap to_world must be a rotation"), std::string::npos) << e;
}

// A diffuse plane (albedo rho, normal +z) under a map whose +y is turned to world +z: the
// irradiance is E = 2 pi int_0^{pi/2} R(theta) cos(theta) sin(theta) d theta, R(theta) the
// map's row means (the bilinear lookup averages to them over u) interpolated linearly between
// rows at theta = pi j / (h - 1) (Mitsuba 3) or pi (j + 1/2) / h, clamped (0.6). L = rho E / pi
// for every light strategy, in both dialects.
TEST_F(EnvmapTest, DiffusePlaneUnderAnEnvironmentForEveryStrategy) {
  for (bool mitsuba3 : {true, false}) {
  const int w = 16, h = 9;
  auto texel = [&](int i, int j) {
    float sun = i == 5 && j == 2 ? 40.0f : 0.0f;
    return Color(0.3f + 0.2f * float((i * 5 + j) % 3) + sun);
  };
  write_map("sky.exr", w, h, texel);
  std::vector<double> row_mean(h, 0);
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) row_mean[j] += texel(i, j).x / w;
  auto row_radiance = [&](double theta) {
    double py = mitsuba3 ? theta / kPiD * (h - 1) : std::clamp(theta / kPiD * h - 0.5, 0.0, h - 1.0);
    int j = std::min(int(py), h - 2);
    double f = py - j;
    return row_mean[j] * (1 - f) + row_mean[j + 1] * f;
  };
  const int steps = 20000;  // Simpson, even count
  double integral = 0;
  for (int k = 0; k <= steps; ++k) {
    double theta = kPiD / 2 * k / steps;
    double weight = k == 0 || k == steps ? 1 : (k % 2 ? 4 : 2);
    integral += weight * row_radiance(theta) * std::cos(theta) * std::sin(theta);
  }
  integral *= kPiD / 2 / steps / 3;
  const double rho = 0.6, exact = rho / kPiD * 2 * kPiD * integral;

  std::string body = R"(
  <shape type="rectangle"><transform name="to_world"><scale value="100"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>
  <emitter type="envmap"><string name="filename" value="sky.exr"/>
    <transform name="to_world"><rotate x="1" angle="90"/></transform></emitter>)";
  write_text(path("plane.xml"), scene_xml(3, 3, "40,0,30", "0,0,0", "0,0,1", 0.01f, body, 2, mitsuba3));
  Scene scene = load_scene(path("plane.xml"));
  for (LightStrategy strategy : {LightStrategy::Mis, LightStrategy::LightOnly, LightStrategy::BsdfOnly}) {
    RenderSettings settings;
    settings.spp = 65536;
    settings.strategy = strategy;
    settings.crop = Window{1, 1, 1, 1};
    ChannelStats s = channel_stats(render_scene(scene, settings).image, 0);
    fmt::print("env-lit plane, Mitsuba {}, strategy {}: {:.5f} +- {:.5f} (exact {:.5f})\n",
               mitsuba3 ? 3 : 0.6, int(strategy), s.mean, s.standard_error, exact);
    EXPECT_NEAR(s.mean, exact, 4 * s.standard_error + 2e-4 * exact) << int(strategy);
  }
  }
}

}  // namespace
}  // namespace darkroom::testing
