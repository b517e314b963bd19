// Properties every BSDF must have, for several parameters and incidence angles (from below
// too, for the models that transmit):
//   sampled weight == eval * |cos| / pdf and sampled pdf == pdf(); reciprocity, generalised
//   across a refracting interface to eval(a, b) / n(a)^2 == eval(b, a) / n(b)^2 (radiance
//   scaling; n the IOR on each direction's side);
//   integral of pdf over the sphere == the fraction of successful non-delta samples;
//   albedo <= 1: the integral of f |cos|, plus the delta lobes' mean weight, with the radiance
//   scaling undone (n(wi)^2 / n(wo)^2) so that it is the fraction of power scattered;
//   a chi-square goodness-of-fit test of sample() against pdf() on (theta, phi) bins, as
//   Mitsuba's test suite does (Pearson's test, pooled bins).
#include "renderer/bsdf/bsdf.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "renderer/rng.h"
#include "renderer/sampling.h"

namespace darkroom {
namespace {

struct Case {
  std::string name;
  Bsdf bsdf;
  // Where a model is not energy conserving or reciprocal by its definition (Mitsuba's
  // principled ones), the bound its albedo keeps and whether transmission is reciprocal.
  double albedo_bound = 1;
  bool reciprocal_transmission = true;
};

Bsdf one_sided(BsdfModel model) { return Bsdf{std::move(model), false, std::nullopt}; }

Roughness roughness(MicrofacetType type, float alpha_u, float alpha_v) {
  return Roughness{type, ConstantTexture{Color(alpha_u)}, ConstantTexture{Color(alpha_v)}};
}

std::vector<Case> cases() {
  Texture white = ConstantTexture{Color(1)};
  Texture grey = ConstantTexture{Color(0.5f, 0.7f, 0.9f)};
  const auto beckmann = MicrofacetType::Beckmann, ggx = MicrofacetType::Ggx;
  std::vector<Case> list = {
      {"diffuse", one_sided(DiffuseBsdf{white})},
      {"plastic", one_sided(PlasticBsdf{grey, Color(1), 1.5f})},
      {"phong3", one_sided(PhongBsdf{white, 3})},
      {"phong40", one_sided(PhongBsdf{white, 40})},
      {"blinn10", one_sided(BlinnPhongBsdf{white, 10})},
      {"blinn120", one_sided(BlinnPhongBsdf{white, 120})},
      {"microfacet8", one_sided(BlinnMicrofacetBsdf{white, 8})},
      {"microfacet200", one_sided(BlinnMicrofacetBsdf{white, 200})},
      {"twosided_phong", Bsdf{PhongBsdf{grey, 10}, true, std::nullopt}},
      {"mitsuba_phong", one_sided(MitsubaPhongBsdf{ConstantTexture{Color(0.5f, 0.4f, 0.3f)},
                                                   ConstantTexture{Color(0.3f)}, 20, 0.4f})},
      {"dielectric", one_sided(DielectricBsdf{1.5f, white, white})},
      {"thindielectric", one_sided(ThinDielectricBsdf{1.5f, white, grey})},
      {"roughdielectric_beckmann", one_sided(RoughDielectricBsdf{1.5f, roughness(beckmann, 0.3f, 0.3f), white, white})},
      {"roughdielectric_ggx", one_sided(RoughDielectricBsdf{1.5f, roughness(ggx, 0.2f, 0.2f), white, white})},
      {"roughdielectric_ggx_aniso", one_sided(RoughDielectricBsdf{1.33f, roughness(ggx, 0.15f, 0.45f), white, grey})},
      {"roughdielectric_beckmann_below1", one_sided(RoughDielectricBsdf{0.7f, roughness(beckmann, 0.4f, 0.4f), white, white})},
      {"conductor_au", one_sided(ConductorBsdf{Color(0.143f, 0.375f, 1.442f), Color(3.983f, 2.386f, 1.603f), white})},
      {"roughconductor_beckmann", one_sided(RoughConductorBsdf{Color(0.2f, 0.92f, 1.1f), Color(3.9f, 2.45f, 2.14f), roughness(beckmann, 0.2f, 0.2f), white})},
      {"roughconductor_ggx_none", one_sided(RoughConductorBsdf{Color(0), Color(1), roughness(ggx, 0.5f, 0.5f), white})},
      {"roughconductor_beckmann_aniso", one_sided(RoughConductorBsdf{Color(0), Color(1), roughness(beckmann, 0.1f, 0.35f), grey})},
      {"roughconductor_ggx_aniso", Bsdf{RoughConductorBsdf{Color(1.66f, 0.88f, 0.52f), Color(9.2f, 6.3f, 4.8f), roughness(ggx, 0.3f, 0.08f), white}, true, std::nullopt}},
      {"mask_diffuse", Bsdf{DiffuseBsdf{grey}, false, Texture{ConstantTexture{Color(0.3f)}}}},
  };
  MitsubaPlasticBsdf plastic;
  plastic.diffuse = grey;
  plastic.eta = 1.5f;
  prepare(plastic);
  list.push_back({"mitsuba_plastic", one_sided(plastic)});
  plastic.nonlinear = true;
  plastic.eta = 1.7f;
  prepare(plastic);
  list.push_back({"mitsuba_plastic_nonlinear", one_sided(plastic)});
  RoughPlasticBsdf rough;
  rough.diffuse = grey;
  rough.eta = 1.5f;
  rough.distribution = Microfacet{beckmann, 0.2f, 0.2f};
  prepare(rough);
  list.push_back({"roughplastic_beckmann", one_sided(rough)});
  rough.diffuse = white;
  rough.specular = grey;
  rough.eta = 1.49f;
  rough.nonlinear = true;
  rough.distribution = Microfacet{ggx, 0.4f, 0.4f};
  prepare(rough);
  list.push_back({"roughplastic_ggx_nonlinear", one_sided(rough)});
  auto constant = [](float v) { return Texture{ConstantTexture{Color(v)}}; };
  PrincipledBsdf principled;  // every reflecting lobe at once
  principled.base_color = grey;
  principled.roughness = constant(0.3f);
  principled.metallic = constant(0.3f);
  principled.spec_tint = constant(0.5f);
  principled.sheen = constant(0.5f);
  principled.sheen_tint = constant(0.4f);
  principled.clearcoat = constant(0.7f);
  principled.clearcoat_gloss = constant(0.5f);
  principled.flatness = constant(0.3f);
  // Burley's model adds its diffuse lobe to the specular one without taking the specular's share
  // out, and Mitsuba's sheen has no 1/pi (Burley 2012's code has it so too): the albedo passes
  // 1 at grazing incidence (1.103 at cos 0.22 here; 1.078 without sheen and clearcoat). Where
  // the model is a microfacet conductor or a Lambertian sheet, bsdf_mitsuba_test holds it to
  // those exactly.
  list.push_back({"principled", one_sided(principled), 1.15});
  list.push_back({"twosided_principled", Bsdf{principled, true, std::nullopt}, 1.15});
  principled = PrincipledBsdf{};  // transmitting, anisotropic
  principled.base_color = grey;
  principled.roughness = constant(0.4f);
  principled.anisotropic = constant(0.6f);
  principled.spec_trans = constant(0.7f);
  principled.metallic = constant(0.1f);
  principled.eta = 1.4f;
  principled.spec_trans_given = principled.anisotropic_given = true;
  list.push_back({"principled_transmitting", one_sided(principled)});
  PrincipledThinBsdf thin;
  thin.base_color = grey;
  thin.roughness = constant(0.6f);
  thin.anisotropic = constant(0.4f);
  thin.spec_trans = constant(0.5f);
  thin.diff_trans = constant(0.8f);
  thin.sheen = constant(0.6f);
  thin.spec_tint = constant(0.3f);
  thin.eta = constant(1.5f);
  // Mitsuba's thin transmission mirrors wi to wo's side to find the half vector, then checks
  // each direction's side of the microfacet: swapping wo and wi changes which checks pass near
  // grazing, so it is not reciprocal there (its reflection is).
  list.push_back({"principledthin", one_sided(thin), 1, false});
  // blendbsdf of a glossy and a diffuse part, and of smooth plastic (a delta lobe) with a
  // two-sided rough conductor.
  BlendBsdf blend;
  blend.weight = constant(0.3f);
  blend.first = std::make_shared<const Bsdf>(
      one_sided(RoughConductorBsdf{Color(0.2f, 0.92f, 1.1f), Color(3.9f, 2.45f, 2.14f),
                                   roughness(ggx, 0.25f, 0.25f), white}));
  blend.second = std::make_shared<const Bsdf>(one_sided(DiffuseBsdf{grey}));
  list.push_back({"blend_conductor_diffuse", one_sided(blend)});
  blend.weight = constant(0.6f);
  blend.first = std::make_shared<const Bsdf>(one_sided(plastic));
  blend.second = std::make_shared<const Bsdf>(
      Bsdf{RoughConductorBsdf{Color(0), Color(1), roughness(beckmann, 0.3f, 0.3f), grey}, true,
           std::nullopt});
  list.push_back({"blend_plastic_twosided_conductor", one_sided(blend)});
  return list;
}

// The IOR on a direction's side: 1 above, eta below, for the refracting models; 1 otherwise.
float side_ior(const Bsdf& bsdf, const V3f& w) {
  if (w.z >= 0) return 1;
  if (const auto* d = std::get_if<DielectricBsdf>(&bsdf.model)) return d->eta;
  if (const auto* d = std::get_if<RoughDielectricBsdf>(&bsdf.model)) return d->eta;
  if (const auto* d = std::get_if<PrincipledBsdf>(&bsdf.model)) return d->eta;
  return 1;
}

V3f direction(float theta, float phi) {
  return V3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

const float kThetas[] = {0.01f, 0.5f, 1.0f, 1.35f};  // incidence angles (radians)
const V2f kUv(0.5f, 0.5f);

// Incidence directions: the angles above, and mirrored below for models that transmit.
std::vector<V3f> incidences(const Case& c) {
  std::vector<V3f> w;
  for (float theta : kThetas) w.push_back(direction(theta, 0.3f));
  if (bsdf_transmits(c.bsdf.model))
    for (float theta : kThetas) w.push_back(direction(kPi - theta, 0.3f));
  return w;
}

// Midpoint rule over the hemisphere (or the whole sphere) in (theta, phi): d omega =
// sin(theta) dtheta dphi. Fine in theta because the sharpest lobes here are ~0.1 rad wide.
template <typename Fn>
double integrate_directions(Fn&& fn, bool sphere, int n_theta = 1024, int n_phi = 512) {
  if (sphere) n_theta *= 2;
  double theta_max = sphere ? kPi : kPi / 2;
  double sum = 0, dt = theta_max / n_theta, dp = 2 * kPi / n_phi;
  for (int i = 0; i < n_theta; ++i) {
    float theta = float((i + 0.5) * dt);
    for (int j = 0; j < n_phi; ++j)
      sum += fn(direction(theta, float((j + 0.5) * dp))) * std::sin(theta);
  }
  return sum * dt * dp;
}

std::optional<BsdfSample> draw(const Bsdf& bsdf, const V3f& wo, std::uint32_t seed, int i) {
  Rng rng(seed, 0, std::uint64_t(i));
  float u_lobe = rng.next_float();
  V2f u(rng.next_float(), rng.next_float());
  return bsdf_sample(bsdf, wo, kUv, u, u_lobe);
}

TEST(BsdfTest, SampleWeightIsEvalTimesCosOverPdf) {
  for (const Case& c : cases())
    for (const V3f& wo : incidences(c)) {
      for (int i = 0; i < 2000; ++i) {
        auto s = draw(c.bsdf, wo, 1, i);
        if (!s || s->delta) continue;
        Color f = bsdf_eval(c.bsdf, wo, s->wi, kUv);
        float pdf = bsdf_pdf(c.bsdf, wo, s->wi, kUv);
        ASSERT_NEAR(s->pdf, pdf, 1e-3f * pdf) << c.name << " wo.z " << wo.z;
        for (int k = 0; k < 3; ++k)
          ASSERT_NEAR(s->weight[k], f[k] * std::fabs(s->wi.z) / pdf, 1e-3f * s->weight[k] + 1e-6f)
              << c.name << " wo.z " << wo.z << " wi.z " << s->wi.z;
      }
    }
}

TEST(BsdfTest, Reciprocity) {
  for (const Case& c : cases()) {
    const bool sphere = bsdf_transmits(c.bsdf.model);
    for (int i = 0; i < 1000; ++i) {
      Rng rng(2, 0, std::uint64_t(i));
      float range = sphere ? kPi : 1.5f;
      V3f a = direction(rng.next_float() * range, rng.next_float() * 6.28f);
      V3f b = direction(rng.next_float() * range, rng.next_float() * 6.28f);
      if (std::fabs(a.z) < 0.02f || std::fabs(b.z) < 0.02f) continue;
      if (a.z * b.z < 0 && !c.reciprocal_transmission) continue;
      float na = side_ior(c.bsdf, a), nb = side_ior(c.bsdf, b);
      Color fab = bsdf_eval(c.bsdf, a, b, kUv) / (na * na);
      Color fba = bsdf_eval(c.bsdf, b, a, kUv) / (nb * nb);
      // Across the interface the generalised half vector wo + eta wi is computed from either end
      // in float, with cancellation in (wo.m + eta wi.m)^2: 1e-3 there, 1e-4 on one side.
      const float tolerance = a.z * b.z < 0 ? 1e-3f : 1e-4f;
      for (int k = 0; k < 3; ++k)
        ASSERT_NEAR(fab[k], fba[k], tolerance * std::max(fab[k], 1e-3f))
            << c.name << " a.z " << a.z << " b.z " << b.z;
    }
  }
}

TEST(BsdfTest, PdfIntegratesToTheSampledFractionAndEnergyIsConserved) {
  for (const Case& c : cases())
    for (const V3f& wo : incidences(c)) {
      const bool sphere = bsdf_transmits(c.bsdf.model);
      const float n_wo = side_ior(c.bsdf, wo);
      double pdf_integral = integrate_directions(
          [&](const V3f& wi) { return bsdf_pdf(c.bsdf, wo, wi, kUv); }, sphere);
      double albedo = integrate_directions(
          [&](const V3f& wi) {
            float n = side_ior(c.bsdf, wi) / n_wo;
            return double(max_component(bsdf_eval(c.bsdf, wo, wi, kUv))) * std::fabs(wi.z) * n * n;
          },
          sphere);
      // The fraction of sample() calls that return a non-delta direction, and the delta lobes'
      // share of the albedo (their mean weight over all calls, radiance scaling undone).
      const int n = 200000;
      int smooth = 0;
      double delta_sum = 0, delta_sum2 = 0;
      for (int i = 0; i < n; ++i) {
        auto s = draw(c.bsdf, wo, 3, i);
        if (!s) continue;
        if (!s->delta) {
          ++smooth;
          continue;
        }
        float scale = side_ior(c.bsdf, s->wi) / n_wo;
        double w = max_component(s->weight) * scale * scale;
        delta_sum += w;
        delta_sum2 += w * w;
      }
      double fraction = double(smooth) / n;
      double binomial = std::sqrt(fraction * (1 - fraction) / n);
      EXPECT_NEAR(pdf_integral, fraction, 4 * binomial + 2e-3) << c.name << " wo.z " << wo.z;
      if (wo.z > 0.99f && smooth == n) {
        // At normal incidence the only loss is of half vectors beyond 45 degrees (wi = reflect(wo,
        // h) would point below the horizon): (cos 45)^(n+1) for Blinn-Phong's pdf(h) ~ cos^n, (cos
        // 45)^(n+2) for the microfacet's D(h) cos; none for diffuse and Phong.
        double expected = 1;
        if (const auto* b = std::get_if<BlinnPhongBsdf>(&c.bsdf.model))
          expected -= std::pow(std::sqrt(0.5), b->exponent + 1);
        if (const auto* m = std::get_if<BlinnMicrofacetBsdf>(&c.bsdf.model))
          expected -= std::pow(std::sqrt(0.5), m->exponent + 2);
        if (std::holds_alternative<DiffuseBsdf>(c.bsdf.model) ||
            std::holds_alternative<PhongBsdf>(c.bsdf.model) ||
            std::holds_alternative<BlinnPhongBsdf>(c.bsdf.model) ||
            std::holds_alternative<BlinnMicrofacetBsdf>(c.bsdf.model)) {
          EXPECT_NEAR(pdf_integral, expected, 2e-3) << c.name;
        }
      }
      double delta_albedo = delta_sum / n;
      double delta_error = std::sqrt(std::max(0.0, delta_sum2 / n - delta_albedo * delta_albedo) / n);
      if (const auto* p = std::get_if<PlasticBsdf>(&c.bsdf.model)) {
        delta_albedo = plastic_specular_probability(*p, wo.z);  // exact: weight 1 per choice
        delta_error = 0;
      }
      EXPECT_LE(albedo + delta_albedo, c.albedo_bound + 5e-3 + 4 * delta_error)
          << c.name << " wo.z " << wo.z << " smooth " << albedo << " delta " << delta_albedo;
      if (std::holds_alternative<DiffuseBsdf>(c.bsdf.model) && !c.bsdf.opacity) {
        EXPECT_NEAR(albedo, 1.0, 1e-4);
      }
    }
}

// Wilson and Hilferty's (1931) approximation of the chi-square quantile for k degrees of
// freedom at standard normal quantile z.
double chi2_quantile(int k, double z) {
  double a = 2.0 / (9.0 * k);
  return k * std::pow(1 - a + z * std::sqrt(a), 3);
}

TEST(BsdfTest, ChiSquareOfSamplingAgainstPdf) {
  const int n_phi = 32, sub = 8, n_samples = 200000;
  for (const Case& c : cases())
    for (const V3f& wo : incidences(c)) {
      const bool sphere = bsdf_transmits(c.bsdf.model);
      const int n_theta = sphere ? 32 : 16;
      const double theta_max = sphere ? kPi : kPi / 2;
      std::vector<double> observed(n_theta * n_phi, 0), expected(n_theta * n_phi, 0);
      for (int i = 0; i < n_samples; ++i) {
        auto s = draw(c.bsdf, wo, 4, i);
        if (!s || s->delta) continue;
        float t = std::acos(std::clamp(s->wi.z, -1.0f, 1.0f));
        float p = std::atan2(s->wi.y, s->wi.x);
        if (p < 0) p += 2 * kPi;
        int bt = std::min(int(t / theta_max * n_theta), n_theta - 1),
            bp = std::min(int(p / (2 * kPi) * n_phi), n_phi - 1);
        observed[bt * n_phi + bp] += 1;
      }
      const double dt = theta_max / n_theta, dp = 2 * kPi / n_phi;
      for (int bt = 0; bt < n_theta; ++bt)
        for (int bp = 0; bp < n_phi; ++bp) {
          double sum = 0;
          for (int i = 0; i < sub; ++i)
            for (int j = 0; j < sub; ++j) {
              double t = (bt + (i + 0.5) / sub) * dt, p = (bp + (j + 0.5) / sub) * dp;
              sum += bsdf_pdf(c.bsdf, wo, direction(float(t), float(p)), kUv) * std::sin(t);
            }
          expected[bt * n_phi + bp] = sum * (dt / sub) * (dp / sub) * n_samples;
        }
      // Pool bins expecting fewer than 5 samples into one (the usual validity rule).
      double chi2 = 0, pooled_obs = 0, pooled_exp = 0;
      int bins = 0;
      for (std::size_t b = 0; b < observed.size(); ++b) {
        if (expected[b] < 5) {
          pooled_obs += observed[b];
          pooled_exp += expected[b];
          continue;
        }
        chi2 += (observed[b] - expected[b]) * (observed[b] - expected[b]) / expected[b];
        ++bins;
      }
      if (pooled_exp >= 5) {
        chi2 += (pooled_obs - pooled_exp) * (pooled_obs - pooled_exp) / pooled_exp;
        ++bins;
      } else {
        EXPECT_LT(pooled_obs, 20) << c.name << ": samples where the pdf says almost none";
      }
      if (bins < 2) continue;  // delta-only models: nothing to compare
      // Significance 1e-4 per test (z = 3.719): ~150 tests, so a correct sampler fails rarely.
      double limit = chi2_quantile(std::max(bins - 1, 1), 3.719);
      EXPECT_LT(chi2, limit) << c.name << " wo.z " << wo.z << " bins " << bins;
    }
}

TEST(BsdfTest, MirrorReflectsWithSchlickFresnel) {
  Bsdf mirror = one_sided(MirrorBsdf{ConstantTexture{Color(0.5f)}});
  V3f wo = direction(1.0f, 0.3f);
  auto s = bsdf_sample(mirror, wo, kUv, V2f(0.3f, 0.6f), 0.5f);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->delta);
  EXPECT_NEAR(s->wi.x, -wo.x, 1e-6f);
  EXPECT_NEAR(s->wi.z, wo.z, 1e-6f);
  float m = 1 - wo.z;
  EXPECT_NEAR(s->weight.x, 0.5f + 0.5f * m * m * m * m * m, 1e-5f);
  EXPECT_EQ(bsdf_eval(mirror, wo, s->wi, kUv), Color(0));
  EXPECT_FALSE(
      bsdf_sample(mirror, V3f(wo.x, wo.y, -wo.z), kUv, V2f(0.3f, 0.6f), 0.5f));  // one-sided
}

}  // namespace
}  // namespace darkroom
