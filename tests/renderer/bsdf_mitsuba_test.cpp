// Mitsuba's models one by one: Fresnel's limiting cases, the smooth dielectric's lobes and
// radiance scaling, the conductor table, plastic's energy balance, the mask's null lobe, and
// the visible-normal samplers against the distributions they sample.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/bsdf/ior.h"
#include "renderer/rng.h"
#include "renderer/sampling.h"

namespace darkroom {
namespace {

const V2f kUv(0.5f, 0.5f);
const Texture kGrey = ConstantTexture{Color(0.5f, 0.7f, 0.9f)};

V3f direction(float theta, float phi) {
  return V3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

TEST(FresnelTest, LimitingCases) {
  // Matched indices reflect nothing, at any angle and from either side.
  for (float c : {1.0f, 0.5f, 0.1f, -0.3f, -1.0f})
    EXPECT_EQ(fresnel_dielectric(c, 1.0f).reflectance, 0.0f) << c;
  // Normal incidence: ((n1 - n2) / (n1 + n2))^2, the same from both sides.
  for (float eta : {1.33f, 1.5f, 2.419f, 0.7f}) {
    float r0 = (eta - 1) / (eta + 1);
    EXPECT_NEAR(fresnel_dielectric(1, eta).reflectance, r0 * r0, 1e-6f) << eta;
    EXPECT_NEAR(fresnel_dielectric(-1, eta).reflectance, r0 * r0, 1e-6f) << eta;
  }
  // Total internal reflection beyond the critical angle asin(1/1.5) from inside.
  const float critical = std::sqrt(1 - 1 / (1.5f * 1.5f));  // cos of the critical angle
  EXPECT_EQ(fresnel_dielectric(-(critical - 1e-3f), 1.5f).reflectance, 1.0f);
  EXPECT_LT(fresnel_dielectric(-(critical + 1e-3f), 1.5f).reflectance, 1.0f);
  // Grazing incidence reflects everything.
  EXPECT_NEAR(fresnel_dielectric(1e-6f, 1.5f).reflectance, 1.0f, 1e-4f);
  // Snell's law for the refracted cosine: sin_t = sin_i / eta, on the other side.
  DielectricFresnel f = fresnel_dielectric(0.6f, 1.5f);
  EXPECT_NEAR(std::sqrt(1 - f.cos_t * f.cos_t), 0.8f / 1.5f, 1e-6f);
  EXPECT_LT(f.cos_t, 0);
  // Brewster's angle: tan = eta, the p-polarised part vanishes, R = R_s / 2.
  float cos_b = 1 / std::sqrt(1 + 1.5f * 1.5f), sin_b = 1.5f * cos_b;
  float cos_t = std::sqrt(1 - sin_b * sin_b / 2.25f);
  float rs = (cos_b - 1.5f * cos_t) / (cos_b + 1.5f * cos_t);
  EXPECT_NEAR(fresnel_dielectric(cos_b, 1.5f).reflectance, 0.5f * rs * rs, 1e-6f);
}

TEST(FresnelTest, ConductorLimits) {
  // eta = 0, k = 1 (Mitsuba's "none"): a perfect mirror at every angle.
  for (float c : {1.0f, 0.7f, 0.2f, 0.01f}) EXPECT_NEAR(fresnel_conductor(c, 0, 1), 1, 1e-6f);
  // Normal incidence: ((eta - 1)^2 + k^2) / ((eta + 1)^2 + k^2).
  float eta = 0.2f, k = 3.9f;
  EXPECT_NEAR(fresnel_conductor(1, eta, k),
              ((eta - 1) * (eta - 1) + k * k) / ((eta + 1) * (eta + 1) + k * k), 1e-6f);
  // k = 0 is a dielectric seen from outside.
  for (float c : {0.9f, 0.5f, 0.1f})
    EXPECT_NEAR(fresnel_conductor(c, 1.5f, 0), fresnel_dielectric(c, 1.5f).reflectance, 1e-5f);
}

TEST(FresnelTest, DiffuseReflectanceBalance) {
  // Light crossing the interface: (1 - Fdr(1/eta)) eta^2 == 1 - Fdr(eta) (transmission is
  // reciprocal up to the radiance scaling), the identity that makes plastic conserve energy.
  for (double eta : {1.33, 1.5, 2.0}) {
    double inside = fresnel_diffuse_reflectance(1 / eta), outside = fresnel_diffuse_reflectance(eta);
    EXPECT_NEAR((1 - inside) * eta * eta, 1 - outside, 1e-5) << eta;
  }
  EXPECT_NEAR(fresnel_diffuse_reflectance(1.5), 0.0918, 5e-4);  // tabulated value for 1.5
}

TEST(DielectricTest, LobesAreChosenByFresnelAndRefractionScalesRadiance) {
  Bsdf glass{DielectricBsdf{1.5f, kGrey, ConstantTexture{Color(1)}}, false, std::nullopt};
  V3f wo = direction(0.8f, 0.4f);
  const float f = fresnel_dielectric(wo.z, 1.5f).reflectance;
  auto r = bsdf_sample(glass, wo, kUv, V2f(0.5f), f * 0.5f);
  ASSERT_TRUE(r);
  EXPECT_TRUE(r->delta);
  EXPECT_NEAR(r->wi.z, wo.z, 1e-6f);
  EXPECT_NEAR(r->pdf, f, 1e-6f);
  EXPECT_EQ(r->weight, Color(0.5f, 0.7f, 0.9f));
  auto t = bsdf_sample(glass, wo, kUv, V2f(0.5f), f + 0.5f * (1 - f));
  ASSERT_TRUE(t);
  EXPECT_NEAR(t->pdf, 1 - f, 1e-6f);
  EXPECT_NEAR(t->weight.x, 1 / 2.25f, 1e-6f);  // entering: radiance / eta^2
  EXPECT_NEAR(std::hypot(t->wi.x, t->wi.y), std::sin(0.8f) / 1.5f, 1e-5f);  // Snell
  EXPECT_LT(t->wi.z, 0);
  // The reversed path, arriving from inside along wi: radiance * eta^2 on leaving, towards wo.
  auto back = bsdf_sample(glass, t->wi, kUv, V2f(0.5f), 0.999f);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->weight.x, 2.25f, 1e-4f);
  EXPECT_NEAR(back->wi.x, wo.x, 1e-5f);
  EXPECT_NEAR(back->wi.z, wo.z, 1e-5f);
  // Beyond the critical angle from inside: always reflected.
  V3f inside = direction(kPi - 1.0f, 0);  // 57 degrees > 41.8
  for (float u : {0.0f, 0.5f, 0.999f}) {
    auto s = bsdf_sample(glass, inside, kUv, V2f(0.5f), u);
    ASSERT_TRUE(s);
    EXPECT_LT(s->wi.z, 0);
    EXPECT_NEAR(s->pdf, 1, 1e-6f);
  }
  EXPECT_TRUE(bsdf_is_delta(glass));
  EXPECT_TRUE(bsdf_transmits(glass.model));
}

TEST(DielectricTest, ThinSheetPassesStraightThroughWithTheSummedReflectance) {
  Bsdf sheet{ThinDielectricBsdf{1.5f, ConstantTexture{Color(1)}, ConstantTexture{Color(1)}}, false,
             std::nullopt};
  V3f wo = direction(0.5f, 1);
  float r = fresnel_dielectric(wo.z, 1.5f).reflectance;
  auto s = bsdf_sample(sheet, wo, kUv, V2f(0.5f), 0.999f);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->wi, -wo);
  EXPECT_NEAR(s->pdf, 1 - 2 * r / (1 + r), 1e-6f);
  EXPECT_EQ(s->weight, Color(1));
}

TEST(ConductorTest, NamedTableHoldsMitsubasMaterials) {
  // Every material of Mitsuba 3's data folder (71 pairs of .eta/.k files), among them every
  // one its documentation lists.
  EXPECT_EQ(named_conductors().size(), 71u);
  for (const char* name : {"a-C", "Ag", "Al", "AlAs", "AlSb", "Au", "Be", "Cr", "CsI", "Cu", "Cu2O",
                           "CuO", "d-C", "Hg", "HgTe", "Ir", "K", "Li", "MgO", "Mo", "Na_palik",
                           "Nb", "Ni_palik", "Rh", "Se", "SiC", "SnTe", "Ta", "Te", "ThF4", "TiC",
                           "TiN", "TiO2", "VC", "V_palik", "VN", "W", "Cu_palik", "Au"}) {
    const NamedConductor* c = find_conductor(name);
    ASSERT_NE(c, nullptr) << name;
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(c->eta[i], 0) << name;
      EXPECT_GE(c->k[i], 0) << name;
    }
  }
  EXPECT_EQ(find_conductor("none"), nullptr);
  EXPECT_EQ(find_conductor("au"), nullptr);  // case-sensitive, as Mitsuba's file names
  // Gold reflects red more than blue at normal incidence, silver almost flat and bright.
  const NamedConductor* au = find_conductor("Au");
  Color gold = fresnel_conductor(1, au->eta, au->k);
  EXPECT_GT(gold.x, 0.9f);
  EXPECT_LT(gold.z, 0.5f);
  const NamedConductor* ag = find_conductor("Ag");
  Color silver = fresnel_conductor(1, ag->eta, ag->k);
  EXPECT_GT(silver.z, 0.9f);
}

TEST(IorTest, NamedIorsAreMitsubas) {
  EXPECT_EQ(named_iors().size(), 23u);
  EXPECT_DOUBLE_EQ(*find_ior("bk7"), 1.5046);
  EXPECT_DOUBLE_EQ(*find_ior("Acrylic Glass"), 1.49);  // compared lower-cased
  EXPECT_DOUBLE_EQ(*find_ior("diamond"), 2.419);
  EXPECT_DOUBLE_EQ(*find_ior("air"), 1.000277);
  EXPECT_FALSE(find_ior("glass"));
}

TEST(PlasticTest, WhiteLinearPlasticReflectsEverything) {
  // rho = 1, linear: specular F(wo) + diffuse (1 - F(wo)) (1 - Fdr(eta)) / (eta^2 (1 - Fdr(1/eta)))
  // = 1 exactly (FresnelTest.DiffuseReflectanceBalance); integrated here by quadrature.
  MitsubaPlasticBsdf p;
  p.diffuse = ConstantTexture{Color(1)};
  p.eta = 1.5f;
  prepare(p);
  Bsdf bsdf{p, false, std::nullopt};
  for (float theta : {0.1f, 0.7f, 1.3f}) {
    V3f wo = direction(theta, 0);
    double sum = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      float mu = (i + 0.5f) / n;
      sum += bsdf_eval(bsdf, wo, V3f(std::sqrt(1 - mu * mu), 0, mu), kUv).x * mu;
    }
    double albedo = 2 * kPi * sum / n + fresnel_dielectric(wo.z, 1.5f).reflectance;
    EXPECT_NEAR(albedo, 1.0, 2e-4) << theta;
  }
}

TEST(MaskTest, NullLobePassesThroughWithProbabilityOneMinusOpacity) {
  Bsdf masked{DiffuseBsdf{ConstantTexture{Color(1)}}, false, Texture{ConstantTexture{Color(0.25f)}}};
  V3f wo = direction(0.6f, 0.2f);
  auto pass = bsdf_sample(masked, wo, kUv, V2f(0.3f), 0.5f);
  ASSERT_TRUE(pass);
  EXPECT_TRUE(pass->delta);
  EXPECT_EQ(pass->wi, -wo);
  EXPECT_EQ(pass->weight, Color(1));
  EXPECT_NEAR(pass->pdf, 0.75f, 1e-6f);
  auto hit = bsdf_sample(masked, wo, kUv, V2f(0.3f), 0.1f);
  ASSERT_TRUE(hit);
  EXPECT_FALSE(hit->delta);
  EXPECT_NEAR(hit->pdf, 0.25f * hit->wi.z / kPi, 1e-6f);
  EXPECT_NEAR(bsdf_eval(masked, wo, hit->wi, kUv).x, 0.25f / kPi, 1e-6f);
  // From the back a one-sided nested model is black, but the null lobe still passes.
  V3f back(wo.x, wo.y, -wo.z);
  EXPECT_FALSE(bsdf_sample(masked, back, kUv, V2f(0.3f), 0.1f));
  EXPECT_TRUE(bsdf_sample(masked, back, kUv, V2f(0.3f), 0.5f));
}

// blendbsdf of two diffuse parts is the diffuse of the blended albedo (weight clamped to
// [0, 1]); a delta part keeps its weight, its probability scaled by its share.
TEST(BlendTest, DiffusePartsBlendTheirAlbedosAndDeltaPartsKeepTheirWeight) {
  const Color a(0.2f, 0.4f, 0.6f), b(0.9f, 0.1f, 0.5f);
  for (float w : {0.0f, 0.3f, 1.0f, 1.7f}) {
    BlendBsdf blend;
    blend.weight = ConstantTexture{Color(w)};
    blend.first = std::make_shared<const Bsdf>(Bsdf{DiffuseBsdf{ConstantTexture{a}}, false, std::nullopt});
    blend.second = std::make_shared<const Bsdf>(Bsdf{DiffuseBsdf{ConstantTexture{b}}, false, std::nullopt});
    const Bsdf bsdf{blend, false, std::nullopt};
    const float wc = std::min(w, 1.0f);
    const Bsdf reference{DiffuseBsdf{ConstantTexture{a * (1 - wc) + b * wc}}, false, std::nullopt};
    const V3f wo = direction(0.7f, 0.1f), wi = direction(0.4f, 2.0f);
    const Color f = bsdf_eval(bsdf, wo, wi, kUv), g = bsdf_eval(reference, wo, wi, kUv);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f[k], g[k], 1e-6f) << w;
    EXPECT_NEAR(bsdf_pdf(bsdf, wo, wi, kUv), bsdf_pdf(reference, wo, wi, kUv), 1e-6f);
    EXPECT_EQ(bsdf_eval(bsdf, V3f(wo.x, wo.y, -wo.z), wi, kUv), Color(0));  // one-sided parts
  }
  BlendBsdf glass_and_diffuse;
  glass_and_diffuse.weight = ConstantTexture{Color(0.25f)};
  glass_and_diffuse.first = std::make_shared<const Bsdf>(
      Bsdf{DielectricBsdf{1.5f, kGrey, ConstantTexture{Color(1)}}, false, std::nullopt});
  glass_and_diffuse.second =
      std::make_shared<const Bsdf>(Bsdf{DiffuseBsdf{kGrey}, false, std::nullopt});
  const Bsdf bsdf{glass_and_diffuse, false, std::nullopt};
  const V3f wo = direction(0.8f, 0.4f);
  // u_lobe 0.9: the glass (above the weight), its own u_lobe (0.9 - 0.25) / 0.75 = 0.867,
  // beyond F: refraction of weight 1/eta^2 and probability (1 - F) * 0.75.
  auto s = bsdf_sample(bsdf, wo, kUv, V2f(0.5f), 0.9f);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->delta);
  const float f = fresnel_dielectric(wo.z, 1.5f).reflectance;
  EXPECT_NEAR(s->pdf, (1 - f) * 0.75f, 1e-6f);
  EXPECT_NEAR(s->weight.x, 1 / 2.25f, 1e-6f);
  EXPECT_TRUE(bsdf_transmits(bsdf.model));
  EXPECT_FALSE(bsdf_is_delta(bsdf));
}

// The visible-normal samplers draw m with density D_w(m): the histogram of sampled normals
// over cos(theta_m) bands matches the integral of D_w over each band.
TEST(MicrofacetTest, VisibleNormalSamplesFollowTheirDensity) {
  for (MicrofacetType type : {MicrofacetType::Beckmann, MicrofacetType::Ggx})
    for (float theta : {0.0f, 0.8f, 1.5f}) {
      Microfacet d{type, 0.3f, 0.6f};
      V3f w = direction(theta, 0.7f);
      const int bands = 20, n = 100000;
      std::vector<double> observed(bands, 0), expected(bands, 0);
      for (int i = 0; i < n; ++i) {
        Rng rng(9, 0, std::uint64_t(i));
        V3f m = sample_visible_normal(d, w, V2f(rng.next_float(), rng.next_float()));
        ASSERT_GE(m.z, 0);
        observed[std::min(int(m.z * bands), bands - 1)] += 1;
      }
      // Midpoint rule over (cos theta_m, phi_m).
      const int nc = 2000, np = 400;
      double total = 0;
      for (int i = 0; i < nc; ++i)
        for (int j = 0; j < np; ++j) {
          float c = (i + 0.5f) / nc, phi = 2 * kPi * (j + 0.5f) / np;
          V3f m(std::sqrt(1 - c * c) * std::cos(phi), std::sqrt(1 - c * c) * std::sin(phi), c);
          double p = visible_normal_pdf(d, w, m) * (2 * kPi / np) / nc;
          expected[std::min(int(c * bands), bands - 1)] += p * n;
          total += p;
        }
      EXPECT_NEAR(total, 1.0, 2e-3) << int(type) << " theta " << theta;
      for (int b = 0; b < bands; ++b)
        EXPECT_NEAR(observed[b], expected[b], 5 * std::sqrt(expected[b]) + 3)
            << int(type) << " theta " << theta << " band " << b;
    }
}

}  // namespace
}  // namespace darkroom
