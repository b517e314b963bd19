// Mitsuba's principled BSDFs where they reduce to models with exact answers: fully metallic and
// white, `principled` is the GGX rough conductor of an ideal mirror (the same value and pdf);
// `principledthin` with diff_trans = 2 is a Lambertian transmitter (a white one passes all
// light on); the clearcoat's GTR1 distribution is normalised and sampled with its density.
// Reading them from files: Mitsuba's defaults, `specular` as an IOR, refusals.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/principled_lobes.h"
#include "renderer/rng.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

const V2f kUv(0.5f, 0.5f);

Texture constant(float v) { return ConstantTexture{Color(v)}; }

V3f direction(float theta, float phi) {
  return V3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

V3f random_direction(Rng& rng, bool upper) {
  const float z = upper ? rng.next_float() : 2 * rng.next_float() - 1;
  return direction(std::acos(z), 2 * kPi * rng.next_float());
}

TEST(PrincipledTest, MetallicWhiteIsTheIdealRoughConductor) {
  for (float roughness : {0.2f, 0.5f})
    for (float anisotropic : {0.0f, 0.7f}) {
      PrincipledBsdf p;
      p.base_color = constant(1);
      p.metallic = constant(1);
      p.roughness = constant(roughness);
      p.anisotropic = constant(anisotropic);
      const Microfacet d = principled::specular_distribution(roughness, anisotropic);
      RoughConductorBsdf c;  // eta 0, k 1: F = 1
      c.roughness = Roughness{MicrofacetType::Ggx, constant(d.alpha_u), constant(d.alpha_v), true};
      const Bsdf principled{p, false, std::nullopt}, conductor{c, false, std::nullopt};
      Rng rng(5, 0, 0);
      for (int i = 0; i < 500; ++i) {
        const V3f wo = random_direction(rng, true), wi = random_direction(rng, true);
        const float f = bsdf_eval(conductor, wo, wi, kUv).x;
        EXPECT_NEAR(bsdf_eval(principled, wo, wi, kUv).x, f, 1e-4f * f + 1e-7f);
        const float pdf = bsdf_pdf(conductor, wo, wi, kUv);
        EXPECT_NEAR(bsdf_pdf(principled, wo, wi, kUv), pdf, 1e-4f * pdf + 1e-7f);
      }
      // Nothing from below (no transmission), as Mitsuba's.
      EXPECT_EQ(bsdf_eval(principled, V3f(0, 0.6f, -0.8f), V3f(0, -0.6f, -0.8f), kUv), Color(0));
    }
}

TEST(PrincipledTest, ThinSheetWithFullDiffuseTransmissionIsLambertian) {
  PrincipledThinBsdf t;
  t.base_color = ConstantTexture{Color(1, 0.6f, 0.3f)};
  t.diff_trans = constant(2);  // Mitsuba's range [0, 2]: all of the diffuse goes through
  const Bsdf sheet{t, false, std::nullopt};
  for (float theta : {0.2f, 1.0f, 2.5f}) {
    const V3f wo = direction(theta, 0.4f);
    // Midpoint rule over the sphere: the albedo is the base colour, all of it transmitted.
    double reflected = 0, transmitted = 0;
    const int n_theta = 400, n_phi = 64;
    for (int i = 0; i < n_theta; ++i)
      for (int j = 0; j < n_phi; ++j) {
        const float th = kPi * (i + 0.5f) / n_theta, ph = 2 * kPi * (j + 0.5f) / n_phi;
        const V3f wi = direction(th, ph);
        const double w = bsdf_eval(sheet, wo, wi, kUv).x * std::fabs(wi.z) * std::sin(th) *
                         (kPi / n_theta) * (2 * kPi / n_phi);
        (wi.z * wo.z > 0 ? reflected : transmitted) += w;
      }
    EXPECT_NEAR(transmitted, 1, 2e-3) << theta;
    EXPECT_EQ(reflected, 0) << theta;
    // And sampling draws only the other side, with weight = the base colour.
    for (int i = 0; i < 100; ++i) {
      Rng rng(6, 0, std::uint64_t(i));
      const auto s = bsdf_sample(sheet, wo, kUv, V2f(rng.next_float(), rng.next_float()),
                                 rng.next_float());
      ASSERT_TRUE(s);
      EXPECT_LT(s->wi.z * wo.z, 0);
      EXPECT_NEAR(s->weight.y, 0.6f, 1e-5f);
    }
  }
}

TEST(PrincipledTest, Gtr1IsNormalisedAndSampledWithItsDensity) {
  for (float gloss : {0.0f, 0.5f, 0.9f}) {
    const float alpha = principled::clearcoat_alpha(gloss);
    // The integral of D(m) m.z over the hemisphere, in u = cos^2 (d omega = pi du over the
    // turn of phi; the grid is even in u, fine enough near u = 1 where D is sharp), and its
    // share below u = 1/2.
    double integral = 0, below_half = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      const double c2 = (i + 0.5) / n, c = std::sqrt(c2);
      const double w =
          principled::gtr1_d(alpha, V3f(float(std::sqrt(1 - c2)), 0, float(c))) * kPi / n;
      integral += w;
      if (c2 < 0.5) below_half += w;
    }
    EXPECT_NEAR(integral, 1, 2e-3) << gloss;
    // The sampled normals fall below u = 1/2 as often.
    int count = 0;
    const int samples = 100000;
    for (int i = 0; i < samples; ++i) {
      Rng rng(7, 0, std::uint64_t(i));
      const V3f m = principled::gtr1_sample(alpha, V2f(rng.next_float(), rng.next_float()));
      ASSERT_NEAR(m.length(), 1, 1e-5f);
      if (m.z * m.z < 0.5f) ++count;
    }
    const double expected = below_half / integral;
    EXPECT_NEAR(double(count) / samples, expected,
                4 * std::sqrt(expected * (1 - expected) / samples) + 1e-3)
        << gloss;
  }
}

class PrincipledParserTest : public TempDirTest {
 protected:
  Bsdf load(const std::string& bsdf) {
    write_text(path("s.xml"),
               fmt::format("<scene version=\"3.0.0\"><shape type=\"sphere\">{}</shape></scene>", bsdf));
    Scene scene = load_scene(path("s.xml"));
    return scene.bsdfs.at(scene.shapes.at(0).bsdf);
  }
  std::string error_of(const std::string& bsdf) {
    write_text(path("s.xml"),
               fmt::format("<scene version=\"3.0.0\"><shape type=\"sphere\">\n{}\n</shape></scene>", bsdf));
    return load_error(path("s.xml"));
  }
};

TEST_F(PrincipledParserTest, DefaultsSpecularAndRefusals) {
  auto p = std::get<PrincipledBsdf>(load("<bsdf type=\"principled\"/>").model);
  EXPECT_NEAR(p.eta, 1.5f, 1e-6f);  // specular 0.5
  EXPECT_EQ(texture_mean(p.base_color), Color(0.5f));
  EXPECT_EQ(texture_mean(p.roughness), Color(0.5f));
  EXPECT_FALSE(p.spec_trans_given);
  p = std::get<PrincipledBsdf>(
      load("<bsdf type=\"principled\"><float name=\"specular\" value=\"0.3\"/>"
           "<float name=\"spec_trans\" value=\"0.5\"/></bsdf>")
          .model);
  EXPECT_NEAR(p.eta, 2 / (1 - std::sqrt(0.08 * 0.3)) - 1, 1e-5);
  EXPECT_TRUE(p.spec_trans_given);
  EXPECT_NEAR(std::get<PrincipledBsdf>(
                  load("<bsdf type=\"principled\"><float name=\"eta\" value=\"1.33\"/></bsdf>").model)
                  .eta,
              1.33f, 1e-6f);
  std::string e = error_of(
      "<bsdf type=\"principled\"><float name=\"eta\" value=\"1.3\"/>"
      "<float name=\"specular\" value=\"0.3\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:2: principled: give either 'eta' or 'specular'"), std::string::npos) << e;
  // Reflective principled may be two-sided; a transmitting one may not (as Mitsuba's twosided).
  EXPECT_TRUE(load("<bsdf type=\"twosided\"><bsdf type=\"principled\"/></bsdf>").two_sided);
  e = error_of("<bsdf type=\"twosided\"><bsdf type=\"principled\">"
               "<float name=\"spec_trans\" value=\"0.5\"/></bsdf></bsdf>");
  EXPECT_NE(e.find("twosided cannot wrap 'principled'"), std::string::npos) << e;
  // Scalars read as Mitsuba's eval_1: a checkerboard's colours swapped.
  p = std::get<PrincipledBsdf>(
      load("<bsdf type=\"principled\"><texture type=\"checkerboard\" name=\"metallic\">"
           "<float name=\"color0\" value=\"0.7\"/><float name=\"color1\" value=\"0.1\"/>"
           "</texture></bsdf>")
          .model);
  EXPECT_EQ(std::get<CheckerboardTexture>(p.metallic).color0, Color(0.1f));
  auto t = std::get<PrincipledThinBsdf>(load("<bsdf type=\"principledthin\"/>").model);
  EXPECT_EQ(texture_mean(t.eta), Color(1.5f));
  EXPECT_EQ(texture_mean(t.diff_trans), Color(0));
}

}  // namespace
}  // namespace darkroom::testing
