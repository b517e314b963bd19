// Mitsuba's envmap emitter: its latitude-longitude convention (a map with one bright texel shows
// it where Mitsuba 3 puts it, also through to_world), its sampling (pdf consistent, integrating
// to 1) and a furnace-style analytic check: a diffuse plane under a map lit mostly by one "sun"
// texel, for every light strategy; a plane under a map of one bright texel against the closed
// form of its irradiance (which tells the texel placement apart from half a texel off). Test
// maps are small EXRs written here.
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

// The irradiance a map of one bright texel gives a plane, in closed form. Bilinear between texel
// sample points, the texel's radiance is L0 tent(phi - phi0; 2 pi / W) tent(theta - theta0;
// pi / (H - 1)) (Mitsuba 3's placement); with n.d > 0 over that support,
//   E = L0 [n.x A_s B_s + n.y A_c B_1 - n.z A_s B_c],  d = (sin t sin p, cos t, -sin t cos p),
// where B_1 = h_p, B_s = h_p sin(phi0) S(h_p / 2), B_c = h_p cos(phi0) S(h_p / 2), A_s = h_t / 2 -
// h_t cos(2 theta0) S(h_t) / 2, A_c = h_t sin(2 theta0) S(h_t) / 2, S(y) = (sin y / y)^2 (the
// tent's Fourier transform: the integral of tent(x - x0; h) cos(k x) is h cos(k x0) S(k h / 2)).
// A white diffuse plane facing n then shows E / pi. Half a texel off in u or v, or a map turned
// the other way, moves the result by several percent (the test checks it would see that).
double one_texel_irradiance(double phi0, double theta0, double hp, double ht, double l0,
                            const V3f& n) {
  auto s = [](double y) { return std::pow(std::sin(y) / y, 2); };
  const double b1 = hp, bs = hp * std::sin(phi0) * s(hp / 2), bc = hp * std::cos(phi0) * s(hp / 2);
  const double as = ht / 2 - ht * std::cos(2 * theta0) * s(ht) / 2;
  const double ac = ht * std::sin(2 * theta0) * s(ht) / 2;
  return l0 * (n.x * as * bs + n.y * ac * b1 - n.z * as * bc);
}

TEST_F(EnvmapTest, PlaneUnderOneBrightTexelSeesTheClosedFormIrradiance) {
  const int w = 64, h = 33, bi = 21, bj = 12;
  const float l0 = 2000;
  write_map("texel.exr", w, h, [&](int i, int j) { return Color(i == bi && j == bj ? l0 : 0.0f); });
  // The plane's normal 70 degrees off the texel's direction, tilted along the diagonal of its
  // theta and phi directions: the texel's support (+-5.6 degrees) stays above the horizon, and
  // the cosine changes fast across it, so that a shift of half a texel either way shows.
  const V3f d0 = mitsuba_texel_direction(bi, bj, w, h);
  const double theta_0 = kPiD * bj / (h - 1), phi_0 = 2 * kPiD * (bi + 0.5) / w;
  const V3f e_theta(float(std::cos(theta_0) * std::sin(phi_0)), float(-std::sin(theta_0)),
                    float(-std::cos(theta_0) * std::cos(phi_0)));
  const V3f e_phi(float(std::cos(phi_0)), 0, float(std::sin(phi_0)));
  const V3f side = normalize(e_theta + e_phi);
  const float tilt = 70 * kPi / 180;
  const V3f n = normalize(d0 * std::cos(tilt) + side * std::sin(tilt));
  const double hp = 2 * kPiD / w, ht = kPiD / (h - 1);
  const double phi0 = 2 * kPiD * (bi + 0.5) / w, theta0 = kPiD * bj / (h - 1);
  const double exact = one_texel_irradiance(phi0, theta0, hp, ht, l0, n) / kPiD;
  // What the test can tell apart: the texel at Mitsuba 0.6's row (j + 1/2) / h, or at a column
  // centre half a texel off (i / w, the corner convention).
  const double row_centred = one_texel_irradiance(phi0, kPiD * (bj + 0.5) / h, hp, ht, l0, n) / kPiD;
  const double column_corner = one_texel_irradiance(phi0 - hp / 2, theta0, hp, ht, l0, n) / kPiD;
  const V3f eye = n * 40.0f + side * 5.0f;
  const std::string body = fmt::format(R"(
  <shape type="rectangle"><transform name="to_world"><scale value="100"/>
      <lookat origin="0,0,0" target="{},{},{}" up="{},{},{}"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="1"/></bsdf></shape>
  <emitter type="envmap"><string name="filename" value="texel.exr"/></emitter>)",
                                       n.x, n.y, n.z, side.x, side.y, side.z);
  write_text(path("plane.xml"), scene_xml(3, 3, fmt::format("{},{},{}", eye.x, eye.y, eye.z),
                                          "0,0,0", fmt::format("{},{},{}", n.x, n.y, n.z), 0.01f,
                                          body, 2, true));
  const Scene scene = load_scene(path("plane.xml"));
  double mis_error = 0;
  for (LightStrategy strategy : {LightStrategy::Mis, LightStrategy::LightOnly, LightStrategy::BsdfOnly}) {
    RenderSettings settings;
    settings.spp = 65536;
    settings.strategy = strategy;
    settings.crop = Window{1, 1, 1, 1};
    const ChannelStats s = channel_stats(render_scene(scene, settings).image, 0);
    fmt::print("one bright texel, plane 70 degrees off it, strategy {}: {:.5f} +- {:.5f} (closed "
               "form {:.5f}; rows at cell centres {:.5f}, columns at corners {:.5f})\n",
               int(strategy), s.mean, s.standard_error, exact, row_centred, column_corner);
    EXPECT_NEAR(s.mean, exact, 4 * s.standard_error + 2e-4 * exact) << int(strategy);
    if (strategy == LightStrategy::Mis) mis_error = s.standard_error;
  }
  // The other placements lie far outside that tolerance (measured: 8 and 26 standard errors).
  EXPECT_GT(std::fabs(row_centred - exact), 6 * mis_error);
  EXPECT_GT(std::fabs(column_corner - exact), 6 * mis_error);
}

}  // namespace
}  // namespace darkroom::testing
