// Furnace scenes with exact answers, checked against a stated confidence bound: the image mean
// must lie within 4 standard errors (from the moment2 channels) of the exact value, plus 1e-5
// for float rounding. With Gaussian errors a correct renderer fails one of these with
// probability ~6e-5 per check; a 1% bias on these sample counts is ~10 standard errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace darkroom::testing
