// Mitsuba 3's `principled` (bsdf.h), as its principled.cpp evaluates, samples and weighs the
// lobes (Mitsuba's si.wi is our wo; its values carry |cos wi|, ours do not):
//   diffuse      (1 - metallic)(1 - spec_trans) base/pi diffuse_shape + sheen (1 - metallic) Fd c
//                (front side only);
//   specular     F D G / (4 |cos_o cos_i|), D and G of the GGX lobe, F principled_fresnel();
//   transmission sqrt(base) (1 - metallic) spec_trans times Walter et al. 2007's eq. 21 with
//                Mitsuba's radiance scaling (as roughdielectric);
//   clearcoat    0.25 clearcoat Schlick(0.04) GTR1 G(0.25), as Mitsuba has it (no 1/(4 cos cos));
// sampled by lobe with Mitsuba's probabilities, each direction's weight f |cos| / the mixture pdf.
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/bsdf/principled_lobes.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

using principled::schlick;
using principled::schlick_weight;
using principled::sees_microfacet;

// The parameters at a surface point.
struct Params {
  Color base;
  float roughness, anisotropic, metallic, spec_trans, spec_tint, sheen, sheen_tint, flatness,
      clearcoat, clearcoat_gloss;
  float brdf, bsdf;  // the weights of the reflecting and the transmitting major lobes
  Microfacet d;
};

float scalar(const Texture& t, const TextureCoords& uv) { return luminance(eval_texture(t, uv)); }

Params params_at(const PrincipledBsdf& b, const TextureCoords& uv) {
  Params p;
  p.base = eval_texture(b.base_color, uv);
  p.roughness = scalar(b.roughness, uv);
  p.anisotropic = scalar(b.anisotropic, uv);
  p.metallic = scalar(b.metallic, uv);
  p.spec_trans = scalar(b.spec_trans, uv);
  p.spec_tint = scalar(b.spec_tint, uv);
  p.sheen = scalar(b.sheen, uv);
  p.sheen_tint = scalar(b.sheen_tint, uv);
  p.flatness = scalar(b.flatness, uv);
  p.clearcoat = scalar(b.clearcoat, uv);
  p.clearcoat_gloss = scalar(b.clearcoat_gloss, uv);
  p.brdf = (1 - p.metallic) * (1 - p.spec_trans);
  p.bsdf = (1 - p.metallic) * p.spec_trans;
  p.d = principled::specular_distribution(p.roughness, p.anisotropic);
  return p;
}

// The probabilities of choosing each lobe given F, the dielectric Fresnel at the microfacet;
// from inside only the interface's reflection and transmission.
struct LobeChoice {
  float diffuse = 0, clearcoat = 0, transmission = 0, reflection = 0;
};

LobeChoice lobe_choice(const PrincipledBsdf& b, const Params& p, bool front, float f) {
  LobeChoice c;
  if (front) {
    c.reflection = b.specular_rate * (1 - p.bsdf * (1 - f));
    c.transmission = b.specular_rate * p.bsdf * (1 - f);
    c.clearcoat = 0.25f * p.clearcoat * b.clearcoat_rate;
    c.diffuse = p.brdf * b.diffuse_rate;
  } else {
    c.reflection = f;
    c.transmission = 1 - f;
  }
  const float total = c.reflection + c.transmission + c.clearcoat + c.diffuse;
  if (!(total > 0)) return LobeChoice{};
  c.reflection /= total;
  c.transmission /= total;
  c.clearcoat /= total;
  c.diffuse /= total;
  return c;
}

// Mitsuba's principled_fresnel: on the front the dielectric's Fresnel blended with Schlick's of
// the base colour (metallic) and of the tinted dielectric (spec_tint); from inside the
// dielectric's alone, weighted by the transmitting lobe's weight.
Color principled_fresnel(const PrincipledBsdf& b, const Params& p, float f_dielectric, float cos_i,
                         bool front) {
  if (!front) return Color(p.bsdf * f_dielectric);
  const float eta_it = cos_i >= 0 ? b.eta : 1 / b.eta;
  Color f_schlick = schlick(p.base, cos_i, b.eta) * p.metallic;
  if (p.spec_tint > 0)
    f_schlick += schlick(principled::tint(p.base) * principled::schlick_r0(eta_it), cos_i, b.eta) *
                 ((1 - p.metallic) * p.spec_tint);
  return Color((1 - p.metallic) * (1 - p.spec_tint) * f_dielectric) + f_schlick;
}

// The half vector of (wo, wi) on the macro normal's side, and eta along the path (wo's side).
struct Half {
  V3f m;
  bool reflection;
  float eta_path;
};

Half half_vector(const PrincipledBsdf& b, const V3f& wo, const V3f& wi) {
  Half h;
  h.reflection = wo.z * wi.z > 0;
  h.eta_path = wo.z > 0 ? b.eta : 1 / b.eta;
  h.m = normalize(wo + wi * (h.reflection ? 1.0f : h.eta_path));
  if (h.m.z < 0) h.m = -h.m;
  return h;
}

Color eval_at(const PrincipledBsdf& b, const Params& p, const V3f& wo, const V3f& wi) {
  if (wo.z == 0 || wi.z == 0) return Color(0);
  const bool front = wo.z > 0;
  const Half h = half_vector(b, wo, wi);
  const bool transmission = !h.reflection;
  const float cos_o = std::fabs(wo.z), cos_i = std::fabs(wi.z);
  const float f = fresnel_dielectric(dot(wo, h.m), b.eta).reflectance;
  const float dm = microfacet_d(p.d, h.m);
  const float g = smith_g1(p.d, wo, h.m) * smith_g1(p.d, wi, h.m);
  Color value(0);
  if (h.reflection && sees_microfacet(h.m, wo, wi, true) && f > 0)
    value += principled_fresnel(b, p, f, dot(wo, h.m), front) * (dm * g / (4 * cos_o * cos_i));
  if (transmission && p.bsdf > 0 && sees_microfacet(h.m, wo, wi, false) && f < 1) {
    const float wo_m = dot(wo, h.m), wi_m = dot(wi, h.m);
    const float denom = wo_m + h.eta_path * wi_m;
    // eta^2 of Walter's eq. 21 cancelled by the radiance scaling 1 / eta^2.
    const float t = std::fabs((1 - f) * dm * g * wo_m * wi_m / (cos_o * cos_i * denom * denom));
    value += Color(std::sqrt(p.base.x), std::sqrt(p.base.y), std::sqrt(p.base.z)) * (p.bsdf * t);
  }
  if (!front || !h.reflection) return value;
  if (p.clearcoat > 0 && sees_microfacet(h.m, wo, wi, true)) {
    const float f_cc = schlick(Color(0.04f), dot(wo, h.m), b.eta).x;
    const float d_cc = principled::gtr1_d(principled::clearcoat_alpha(p.clearcoat_gloss), h.m);
    const Microfacet coat{MicrofacetType::Ggx, 0.25f, 0.25f};
    const float g_cc = smith_g1(coat, wo, h.m) * smith_g1(coat, wi, h.m);
    value += Color(0.25f * p.clearcoat * f_cc * d_cc * g_cc);
  }
  if (p.brdf > 0) {
    const float cos_d = dot(h.m, wi);
    value += p.base * (p.brdf * kInvPi *
                       principled::diffuse_shape(cos_i, cos_o, cos_d, p.roughness, p.flatness));
    if (p.sheen > 0 && p.metallic < 1)
      value += principled::sheen_colour(p.base, p.sheen_tint) *
               (p.sheen * (1 - p.metallic) * schlick_weight(std::fabs(cos_d)));
  }
  return value;
}

float pdf_at(const PrincipledBsdf& b, const Params& p, const V3f& wo, const V3f& wi) {
  if (wo.z == 0 || wi.z == 0) return 0;
  const bool front = wo.z > 0;
  if (!front && !(p.bsdf > 0)) return 0;  // sample() draws nothing from inside
  const Half h = half_vector(b, wo, wi);
  const float f = fresnel_dielectric(dot(wo, h.m), b.eta).reflectance;
  const LobeChoice c = lobe_choice(b, p, front, f);
  const float wi_m = dot(wi, h.m);
  float jacobian;  // |d m / d wi|
  if (h.reflection) {
    jacobian = 1 / std::fabs(4 * wi_m);
  } else {
    const float denom = dot(wo, h.m) + h.eta_path * wi_m;
    jacobian = std::fabs(h.eta_path * h.eta_path * wi_m / (denom * denom));
  }
  const V3f w_up = front ? wo : -wo;
  float pdf = 0;
  if (sees_microfacet(h.m, wo, wi, h.reflection)) {
    const float p_m = visible_normal_pdf(p.d, w_up, h.m) * jacobian;
    pdf += (h.reflection ? c.reflection : c.transmission) * p_m;
    if (h.reflection && c.clearcoat > 0) {
      const float alpha = principled::clearcoat_alpha(p.clearcoat_gloss);
      pdf += c.clearcoat * principled::gtr1_d(alpha, h.m) * h.m.z * jacobian;
    }
  }
  if (h.reflection) pdf += c.diffuse * cosine_hemisphere_pdf(wi.z);
  return pdf;
}

}  // namespace

Color eval(const PrincipledBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return eval_at(b, params_at(b, uv), wo, wi);
}

float pdf(const PrincipledBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return pdf_at(b, params_at(b, uv), wo, wi);
}

std::optional<BsdfSample> sample(const PrincipledBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  if (wo.z == 0) return std::nullopt;
  const Params p = params_at(b, uv);
  const bool front = wo.z > 0;
  if (!front && !(p.bsdf > 0)) return std::nullopt;  // nothing to see from inside
  const V3f w_up = front ? wo : -wo;
  // The specular normal is drawn first: its Fresnel splits reflection from transmission.
  const V3f m = sample_visible_normal(p.d, w_up, u);
  const DielectricFresnel fr = fresnel_dielectric(dot(wo, m), b.eta);
  const LobeChoice c = lobe_choice(b, p, front, fr.reflectance);
  V3f wi;
  if (u_lobe < c.diffuse) {
    wi = sample_cosine_hemisphere(u);
  } else if (u_lobe < c.diffuse + c.clearcoat) {
    const V3f m_cc = principled::gtr1_sample(principled::clearcoat_alpha(p.clearcoat_gloss), u);
    wi = reflect(wo, m_cc);
    if (!(wi.z > 0) || !sees_microfacet(m_cc, wo, wi, true)) return std::nullopt;
  } else if (u_lobe < c.diffuse + c.clearcoat + c.transmission) {
    wi = normalize(refract(wo, m, fr.cos_t, fr.eta_ti));
    if (!(wo.z * wi.z < 0) || !sees_microfacet(m, wo, wi, false)) return std::nullopt;
  } else {
    wi = reflect(wo, m);
    if (!(wo.z * wi.z > 0) || !sees_microfacet(m, wo, wi, true)) return std::nullopt;
  }
  const float pdf = pdf_at(b, p, wo, wi);
  if (!(pdf > 0)) return std::nullopt;
  const Color weight = eval_at(b, p, wo, wi) * (std::fabs(wi.z) / pdf);
  if (is_black(weight)) return std::nullopt;
  return BsdfSample{wi, weight, pdf, false};
}

}  // namespace darkroom
