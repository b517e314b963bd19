// Furnace scenes with exact answers, checked against a stated confidence bound: the image mean
// must lie within 4 standard errors (from the moment2 channels) of the exact value, plus 1e-5
// for float rounding. With Gaussian errors a correct renderer fails one of these with
// probability ~6e-5 per check; a 1% bias on these sample counts is ~10 standard errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/texture/perlin_noise.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kSigmas = 4;
// Float rounding, and ray-origin offsets: inside an enclosing sphere light, where every chord can
// be grazing, they bias the MIS sum by ~1e-6 relative (measured: 1.5000018 +- 7e-7 for 1.5).
constexpr double kRounding = 1e-5;

class FurnaceTest : public TempDirTest {
 protected:
  // A closed sphere seen from its centre, emitting Le inwards with diffuse albedo rho.
  Scene enclosure(int max_depth) {
    std::string body = R"(
  <shape type="sphere">
    <float name="radius" value="1"/>
    <boolean name="flipNormals" value="true"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.25, 0.8"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1, 2, 0.5"/></emitter>
  </shape>)";
    write_text(path("enclosure.xml"),
               scene_xml(8, 8, "0,0,0", "0,0,1", "0,1,0", 90, body, max_depth));
    return load_scene(path("enclosure.xml"));
  }
};

// L = Le (1 - rho^d) / (1 - rho) at depth d; Le / (1 - rho) unbounded.
double enclosure_exact(double le, double rho, int depth) {
  return depth < 0 ? le / (1 - rho) : le * (1 - std::pow(rho, depth)) / (1 - rho);
}

TEST_F(FurnaceTest, ClosedEnclosureMatchesGeometricSeriesAtEveryDepth) {
  const double rho[3] = {0.5, 0.25, 0.8}, le[3] = {1, 2, 0.5};
  for (int depth : {1, 2, 3, 5, -1}) {
    Scene scene = enclosure(depth);
    RenderSettings settings;
    settings.spp = 256;
    settings.seed = 7;
    RenderOutput out = render_scene(scene, settings);
    for (int c = 0; c < 3; ++c) {
      ChannelStats s = channel_stats(out.image, c);
      double exact = enclosure_exact(le[c], rho[c], depth);
      fmt::print("enclosure depth {:2} channel {}: {:.5f} +- {:.5f} (exact {:.5f})\n", depth, c,
                 s.mean, s.standard_error, exact);
      EXPECT_NEAR(s.mean, exact, kSigmas * s.standard_error + kRounding * exact)
          << "depth " << depth << " channel " << c << " stderr " << s.standard_error;
    }
  }
}

TEST_F(FurnaceTest, EnclosureAgreesForEveryLightStrategy) {
  // Depth 2 (emission + one bounce) isolates direct lighting: each estimator alone is unbiased.
  Scene scene = enclosure(2);
  for (LightStrategy strategy :
       {LightStrategy::Mis, LightStrategy::BsdfOnly, LightStrategy::LightOnly}) {
    RenderSettings settings;
    settings.spp = 128;
    settings.strategy = strategy;
    RenderOutput out = render_scene(scene, settings);
    ChannelStats s = channel_stats(out.image, 0);
    fmt::print("enclosure depth 2 strategy {}: {:.7f} +- {:.7f} (exact 1.5)\n", int(strategy),
               s.mean, s.standard_error);
    EXPECT_NEAR(s.mean, 1.5, kSigmas * s.standard_error + kRounding) << int(strategy);
  }
}

TEST_F(FurnaceTest, DiffuseSphereInUniformBackgroundReflectsItsAlbedo) {
  // The sphere fills the view (angular radius asin(1/3) = 19.5 deg > half the fov). A convex
  // diffuse object in radiance 1 returns exactly rho at every depth. BSDF sampling alone makes
  // every sample equal to rho (the bound is float rounding); light sampling the background
  // (uniform sphere) alone or by MIS must agree within the stated bound.
  std::string body = R"(
  <shape type="sphere"><float name="radius" value="1"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.7, 0.3, 0.05"/></bsdf></shape>
  <background><rgb name="radiance" value="1, 1, 1"/></background>)";
  for (int depth : {2, -1}) {
    write_text(path("sphere.xml"), scene_xml(8, 8, "0,0,-3", "0,0,0", "0,1,0", 20, body, depth));
    Scene scene = load_scene(path("sphere.xml"));
    for (LightStrategy strategy :
         {LightStrategy::Mis, LightStrategy::BsdfOnly, LightStrategy::LightOnly}) {
      RenderSettings settings;
      settings.spp = 64;
      settings.strategy = strategy;
      RenderOutput out = render_scene(scene, settings);
      const double rho[3] = {0.7, 0.3, 0.05};
      for (int c = 0; c < 3; ++c) {
        ChannelStats s = channel_stats(out.image, c);
        if (c == 0)
          fmt::print("background furnace depth {} strategy {}: {:.6f} +- {:.6f} (exact 0.7)\n", depth,
                     int(strategy), s.mean, s.standard_error);
        EXPECT_NEAR(s.mean, rho[c], kSigmas * s.standard_error + kRounding)
            << "depth " << depth << " strategy " << int(strategy) << " channel " << c;
        if (strategy == LightStrategy::BsdfOnly) {
          EXPECT_LT(s.standard_error, 1e-6);
        }
      }
    }
  }
}

TEST_F(FurnaceTest, AnEmitterWithoutBsdfReflectsNothing) {
  // A diffuse sphere (albedo 0.8) inside an enclosing emitter of radiance 0.5 that names no
  // BSDF: Mitsuba 0.5, 0.6 and 3 give such an emitter an all-absorbing diffuse, so the enclosure
  // shows exactly 0.5 (a 0.5 diffuse would add its own reflections: 1.0 unbounded) and the
  // sphere 0.8 x 0.5 = 0.4. In both dialects.
  for (bool mitsuba3 : {false, true}) {
    const std::string body = fmt::format(R"(
  <shape type="sphere"><float name="radius" value="10"/>
    <boolean name="{}" value="true"/>
    <emitter type="area"><rgb name="radiance" value="0.5"/></emitter></shape>
  <shape type="sphere"><bsdf type="diffuse"><rgb name="reflectance" value="0.8"/></bsdf></shape>)",
                                         mitsuba3 ? "flip_normals" : "flipNormals");
    write_text(path("s.xml"), scene_xml(9, 9, "0,0,-4", "0,0,0", "0,1,0", 40, body, -1, mitsuba3));
    const Scene scene = load_scene(path("s.xml"));
    RenderSettings settings;
    settings.spp = 512;
    settings.crop = Window{0, 0, 1, 1};  // a corner: the enclosure
    const Image corner = render_scene(scene, settings).image;
    EXPECT_NEAR(corner.at(0, 0, 0), 0.5, 1e-6) << mitsuba3;
    settings.crop = Window{4, 4, 1, 1};  // the centre: the sphere
    const ChannelStats centre = channel_stats(render_scene(scene, settings).image, 0);
    EXPECT_NEAR(centre.mean, 0.4, kSigmas * centre.standard_error + kRounding) << mitsuba3;
  }
}

TEST_F(FurnaceTest, TwoSidedOneSidedAndNonEmittingBackFaces) {
  // A rectangle seen from behind: one-sided diffuse is black, two-sided reflects the background.
  for (bool two_sided : {false, true}) {
    std::string bsdf = R"(<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>)";
    if (two_sided) bsdf = "<bsdf type=\"twosided\">" + bsdf + "</bsdf>";
    std::string body =
        "<shape type=\"rectangle\"><transform name=\"toWorld\"><scale value=\"10\"/></transform>" +
        bsdf + "</shape><background><rgb name=\"radiance\" value=\"1\"/></background>";
    write_text(path("back.xml"), scene_xml(4, 4, "0,0,-1", "0,0,0", "0,1,0", 30, body));
    RenderSettings settings;
    settings.spp = 8;
    settings.strategy = LightStrategy::BsdfOnly;  // exact: every cosine sample sees radiance 1
    RenderOutput out = render_scene(load_scene(path("back.xml")), settings);
    EXPECT_NEAR(channel_stats(out.image, 0).mean, two_sided ? 0.5 : 0.0, 1e-5) << two_sided;
  }
}

// Mitsuba's materials in the white furnace: a sphere filling the view in a uniform background
// of radiance 1, unbounded depth. A lossless material reflects and transmits everything, so
// the image is 1; the dielectrics' radiance scaling (1/eta^2 entering, eta^2 leaving) cancels
// along every path that leaves the sphere.
class MaterialFurnaceTest : public TempDirTest {
 protected:
  ChannelStats furnace(const std::string& bsdf, int spp, bool mitsuba3 = false) {
    std::string body = "<shape type=\"sphere\"><float name=\"radius\" value=\"1\"/>" + bsdf +
                       "</shape><background><rgb name=\"radiance\" value=\"1\"/></background>";
    // fov 40 > the sphere's 39 degrees: every incidence angle, grazing ones included, is seen.
    std::string xml = scene_xml(16, 16, "0,0,-3", "0,0,0", "0,1,0", 40, body);
    if (mitsuba3) {
      for (auto [from, to] : {std::pair{"version=\"0.6.0\"", "version=\"3.0.0\""},
                              {"maxDepth", "max_depth"}, {"toWorld", "to_world"},
                              {"sampleCount", "sample_count"}, {"lookAt", "lookat"}})
        xml.replace(xml.find(from), std::string(from).size(), to);
    }
    write_text(path("furnace.xml"), xml);
    Scene scene = load_scene(path("furnace.xml"));
    EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
    RenderSettings settings;
    settings.spp = spp;
    settings.seed = 11;
    RenderOutput out = render_scene(scene, settings);
    ChannelStats s = channel_stats(out.image, 1);
    fmt::print("furnace {}: {:.6f} +- {:.6f}\n", bsdf, s.mean, s.standard_error);
    return s;
  }
};

TEST_F(MaterialFurnaceTest, LosslessMaterialsGiveOne) {
  // Every path's weight is exactly 1 (Fresnel picks the lobe, scaling cancels) until Russian
  // roulette's rare paths inside the glass: the bound is 4 standard errors plus rounding.
  for (const char* bsdf :
       {R"(<bsdf type="dielectric"/>)",
        R"(<bsdf type="dielectric"><string name="intIOR" value="diamond"/></bsdf>)",
        R"(<bsdf type="thindielectric"/>)", R"(<bsdf type="conductor"><string name="material" value="none"/></bsdf>)",
        R"(<bsdf type="mask"><float name="opacity" value="0.4"/><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="1"/></bsdf></bsdf></bsdf>)"}) {
    ChannelStats s = furnace(bsdf, 64);
    EXPECT_NEAR(s.mean, 1.0, kSigmas * s.standard_error + kRounding) << bsdf;
  }
}

TEST_F(MaterialFurnaceTest, RoughGlassIsCloseToOne) {
  // Walter et al.'s single-scattering microfacet model loses the energy of light scattered
  // more than once between microfacets, and GGX's long tails lose more than Beckmann's (8% of
  // GGX's normals at alpha 0.3 lie beyond 45 degrees). Measured at 256 spp, 16x16 pixels:
  // GGX 0.1: 0.9519 +- 0.0014, Beckmann 0.1: 0.9910 +- 0.0017, GGX 0.5: 0.6575 +- 0.0015.
  struct Case {
    const char* bsdf;
    double max_loss;
  };
  for (const Case& c : {
           Case{R"(<bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.1"/></bsdf>)", 0.07},
           Case{R"(<bsdf type="roughdielectric"><float name="alpha" value="0.1"/></bsdf>)", 0.02},
           Case{R"(<bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.5"/></bsdf>)", 0.4},
       }) {
    ChannelStats s = furnace(c.bsdf, 256);
    EXPECT_LE(s.mean, 1.0 + kSigmas * s.standard_error) << c.bsdf;
    EXPECT_GE(s.mean, 1.0 - c.max_loss) << c.bsdf;
  }
}

// The rough mirror loses to single scattering as the rough glass does (measured at 128 spp,
// 16x16: GGX 0.1: 0.9780 +- 0.0006, Beckmann 0.1: 0.9960 +- 0.0003, GGX 0.3: 0.8837 +- 0.0014);
// Mitsuba's smooth plastic with a white base is exactly 1 (FresnelTest.DiffuseReflectance-
// Balance; measured 1.00005 +- 0.0005), its rough plastic lower (0.9455 +- 0.0005 at alpha 0.2:
// the coat's own loss, and a base term that ignores the coat's masking, as Mitsuba's).
TEST_F(MaterialFurnaceTest, RoughMirrorAndPlasticsStayBelowOne) {
  struct Case {
    const char* bsdf;
    double max_loss;
    bool mitsuba3;
  };
  for (const Case& c : {
           Case{R"(<bsdf type="roughconductor"><string name="material" value="none"/><string name="distribution" value="ggx"/><float name="alpha" value="0.1"/></bsdf>)", 0.03, false},
           Case{R"(<bsdf type="roughconductor"><string name="material" value="none"/><float name="alpha" value="0.1"/></bsdf>)", 0.005, false},
           Case{R"(<bsdf type="roughconductor"><string name="material" value="none"/><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf>)", 0.15, false},
           Case{R"(<bsdf type="plastic"><rgb name="diffuse_reflectance" value="1"/></bsdf>)", 1e-3, true},
           Case{R"(<bsdf type="plastic"><rgb name="diffuse_reflectance" value="1"/><boolean name="nonlinear" value="true"/></bsdf>)", 1e-3, true},
           Case{R"(<bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="1"/><float name="alpha" value="0.2"/></bsdf>)", 0.1, true},
       }) {
    ChannelStats s = furnace(c.bsdf, 128, c.mitsuba3);
    EXPECT_LE(s.mean, 1.0 + kSigmas * s.standard_error + kRounding) << c.bsdf;
    EXPECT_GE(s.mean, 1.0 - c.max_loss - kSigmas * s.standard_error) << c.bsdf;
  }
}

TEST_F(MaterialFurnaceTest, TransmissionAgreesForEveryLightStrategy) {
  // A rough glass and a rough gold sphere inside an emitting enclosure: light sampling through
  // the transmissive lobe (shadow rays leaving from the far side) and BSDF sampling estimate
  // the same depth-limited integral, so the three strategies agree within their errors.
  std::string body = R"(
  <shape type="sphere"><float name="radius" value="4"/><boolean name="flipNormals" value="true"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
  <shape type="sphere"><float name="radius" value="1"/><point name="center" x="-0.6" y="0" z="0"/>
    <bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf></shape>
  <shape type="sphere"><float name="radius" value="0.5"/><point name="center" x="1" y="0" z="0"/>
    <bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.2"/></bsdf></shape>)";
  write_text(path("strategies.xml"), scene_xml(8, 8, "0,0,-3", "0,0,0", "0,1,0", 60, body, 4));
  Scene scene = load_scene(path("strategies.xml"));
  double mean[3], error[3];
  int i = 0;
  for (LightStrategy strategy :
       {LightStrategy::Mis, LightStrategy::BsdfOnly, LightStrategy::LightOnly}) {
    RenderSettings settings;
    settings.spp = 256;
    settings.strategy = strategy;
    ChannelStats s = channel_stats(render_scene(scene, settings).image, 0);
    fmt::print("rough glass and gold, depth 4, strategy {}: {:.5f} +- {:.5f}\n", int(strategy),
               s.mean, s.standard_error);
    mean[i] = s.mean;
    error[i++] = s.standard_error;
  }
  for (int k = 1; k < 3; ++k)
    EXPECT_NEAR(mean[k], mean[0], kSigmas * std::hypot(error[k], error[0]) + kRounding) << k;
}

// A marble-textured diffuse sphere in radiance 1 returns its mean albedo, i.e.
// the marble colour averaged over what each pixel sees, and the veins belong to the object: moving
// sphere and camera together leaves the picture as it was.
TEST_F(FurnaceTest, MarbleSphereInUniformBackgroundGivesItsMeanAlbedo) {
  const std::string marble_bsdf = R"(<bsdf type="diffuse"><texture type="marble" name="reflectance">
      <float name="scale" value="1.5"/><rgb name="color0" value="0.9, 0.8, 0.7"/>
      <rgb name="color1" value="0.1, 0.2, 0.4"/></texture></bsdf>)";
  auto sphere_scene = [&](const std::string& file, float shift) {
    const std::string body = fmt::format(
        R"(<shape type="sphere"><transform name="toWorld"><translate x="{}"/></transform>{}</shape>
      <background><rgb name="radiance" value="1"/></background>)",
        shift, marble_bsdf);
    write_text(path(file), scene_xml(16, 16, fmt::format("{},0,-3", shift), fmt::format("{},0,0", shift),
                                     "0,1,0", 20, body, -1));
    return load_scene(path(file));
  };
  const Scene scene = sphere_scene("marble.xml", 0);
  RenderSettings settings;
  settings.spp = 64;
  settings.strategy = LightStrategy::BsdfOnly;  // each sample is then exactly rho(hit point)
  const Image image = render_scene(scene, settings).image;
  // The expected mean: the same marble at the hits of camera rays through a fine grid of film
  // positions, intersected with the unit sphere here.
  MarbleParameters m;
  m.scale = 1.5f;
  m.color0 = Color(0.9f, 0.8f, 0.7f);
  m.color1 = Color(0.1f, 0.2f, 0.4f);
  Color expected(0);
  int rays = 0;
  constexpr int kGrid = 8;  // per pixel and axis
  for (int y = 0; y < 16 * kGrid; ++y)
    for (int x = 0; x < 16 * kGrid; ++x) {
      V3f o, d;
      camera_ray(scene.camera, (float(x) + 0.5f) / kGrid, (float(y) + 0.5f) / kGrid, o, d);
      const float b = dot(o, d), c = dot(o, o) - 1;
      const float disc = b * b - c;
      ASSERT_GT(disc, 0) << "the sphere fills the view";
      expected += marble(m, o + d * (-b - std::sqrt(disc)));
      ++rays;
    }
  expected /= float(rays);
  for (int ch = 0; ch < 3; ++ch) {
    const ChannelStats s = channel_stats(image, ch);
    // The grid's own error (a finite average of a smooth pattern) dominates the tolerance.
    EXPECT_NEAR(s.mean, expected[ch], 4 * s.standard_error + 2e-3) << ch;
  }
  EXPECT_GT(std::fabs(expected[0] - expected[2]), 0.05);  // veins of both colours are seen
  // Object space: the moved sphere, seen by the moved camera, shows the same veins.
  const Image moved = render_scene(sphere_scene("moved.xml", 5), settings).image;
  double largest = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    largest = std::max(largest, double(std::fabs(image.pixels[i] - moved.pixels[i])));
  EXPECT_LT(largest, 0.02);
}

}  // namespace
}  // namespace darkroom::testing
