// Mitsuba 3's `principledthin` (bsdf.h), as its principledthin.cpp evaluates, samples and weighs
// the lobes. The sheet looks the same from both sides: wo is turned to the upper side and wi
// with it. With st = spec_trans and dt = diff_trans / 2 (Mitsuba's scene range [0, 2]):
//   specular reflection    st F_thin D G / (4 |cos_o cos_i|), GGX of roughness;
//   specular transmission  st base (1 - F) D' G' / (4 |cos_o cos_i|), GGX of roughness scaled by
//                          0.65 eta - 0.35, the half vector that of wi mirrored to wo's side;
//   diffuse reflection     (1 - st)(1 - dt) (base/pi diffuse_shape + sheen Fd c);
//   diffuse transmission   (1 - st) dt base/pi.
// F is the dielectric Fresnel of eta at the half vector, F_thin its blend with the tinted Schlick
// by spec_tint. Mitsuba's si.wi is our wo; its values carry |cos wi|, ours do not.
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/bsdf/principled_lobes.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

using principled::sees_microfacet;

struct Params {
  Color base;
  float roughness, spec_trans, spec_tint, sheen, sheen_tint, flatness, diff_trans, eta;
  Microfacet reflection, transmission;  // the GGX lobes: roughness, and scaled by eta
};

float scalar(const Texture& t, const TextureCoords& uv) { return luminance(eval_texture(t, uv)); }

Params params_at(const PrincipledThinBsdf& b, const TextureCoords& uv) {
  Params p;
  p.base = eval_texture(b.base_color, uv);
  p.roughness = scalar(b.roughness, uv);
  const float anisotropic = scalar(b.anisotropic, uv);
  p.spec_trans = scalar(b.spec_trans, uv);
  p.spec_tint = scalar(b.spec_tint, uv);
  p.sheen = scalar(b.sheen, uv);
  p.sheen_tint = scalar(b.sheen_tint, uv);
  p.flatness = scalar(b.flatness, uv);
  p.diff_trans = scalar(b.diff_trans, uv) / 2;
  p.eta = scalar(b.eta, uv);
  p.reflection = principled::specular_distribution(p.roughness, anisotropic);
  // Burley 2015, fig. 15: a thin sheet's transmission as a rougher reflection.
  p.transmission =
      principled::specular_distribution((0.65f * p.eta - 0.35f) * p.roughness, anisotropic);
  return p;
}

struct LobeChoice {
  float specular_reflection, specular_transmission, diffuse_reflection, diffuse_transmission;
};

LobeChoice lobe_choice(const PrincipledThinBsdf& b, const Params& p) {
  LobeChoice c{p.spec_trans * b.specular_reflectance_rate / 2,
               p.spec_trans * b.specular_transmittance_rate / 2,
               b.diffuse_reflectance_rate * (1 - p.spec_trans) * (1 - p.diff_trans),
               b.diffuse_transmittance_rate * (1 - p.spec_trans) * p.diff_trans};
  const float total = c.specular_reflection + c.specular_transmission + c.diffuse_reflection +
                      c.diffuse_transmission;
  if (!(total > 0)) return LobeChoice{0, 0, 0, 0};
  c.specular_reflection /= total;
  c.specular_transmission /= total;
  c.diffuse_reflection /= total;
  c.diffuse_transmission /= total;
  return c;
}

// The half vector of wo (turned up) and wi mirrored to the upper side.
V3f thin_half_vector(const V3f& wo_up, const V3f& wi_t) {
  return normalize(wo_up + V3f(wi_t.x, wi_t.y, std::fabs(wi_t.z)));
}

Color eval_at(const PrincipledThinBsdf&, const Params& p, const V3f& wo, const V3f& wi) {
  if (wo.z == 0 || wi.z == 0) return Color(0);
  const float side = wo.z > 0 ? 1.0f : -1.0f;
  const V3f wo_up = wo * side, wi_t = wi * side;
  const bool reflection = wi_t.z > 0;
  const float cos_o = wo_up.z, cos_i = std::fabs(wi_t.z);
  const V3f m = thin_half_vector(wo_up, wi_t);
  Color value(0);
  if (p.spec_trans > 0) {
    const float f = fresnel_dielectric(dot(wo_up, m), p.eta).reflectance;
    if (reflection && sees_microfacet(m, wo_up, wi_t, true)) {
      Color f_thin(f * (1 - p.spec_tint));
      if (p.spec_tint > 0)
        f_thin += principled::schlick(principled::tint(p.base) * principled::schlick_r0(p.eta),
                                      dot(wo_up, m), p.eta) *
                  p.spec_tint;
      const Microfacet& d = p.reflection;
      const float dg = microfacet_d(d, m) * smith_g1(d, wo_up, m) * smith_g1(d, wi_t, m);
      value += f_thin * (p.spec_trans * dg / (4 * cos_o * cos_i));
    }
    if (!reflection && sees_microfacet(m, wo_up, wi_t, false)) {
      const Microfacet& d = p.transmission;
      const float dg = microfacet_d(d, m) * smith_g1(d, wo_up, m) * smith_g1(d, wi_t, m);
      value += p.base * (p.spec_trans * (1 - f) * dg / (4 * cos_o * cos_i));
    }
  }
  if (reflection && p.spec_trans < 1 && p.diff_trans < 1) {
    const float cos_d = dot(m, wi_t);
    const float weight = (1 - p.spec_trans) * (1 - p.diff_trans);
    value += p.base * (weight * kInvPi *
                       principled::diffuse_shape(cos_i, cos_o, cos_d, p.roughness, p.flatness));
    if (p.sheen > 0)
      value += principled::sheen_colour(p.base, p.sheen_tint) *
               (p.sheen * weight * principled::schlick_weight(std::fabs(cos_d)));
  }
  if (!reflection && p.spec_trans < 1 && p.diff_trans > 0)
    value += p.base * ((1 - p.spec_trans) * p.diff_trans * kInvPi);
  return value;
}

float pdf_at(const PrincipledThinBsdf& b, const Params& p, const V3f& wo, const V3f& wi) {
  if (wo.z == 0 || wi.z == 0) return 0;
  const float side = wo.z > 0 ? 1.0f : -1.0f;
  const V3f wo_up = wo * side, wi_t = wi * side;
  const bool reflection = wi_t.z > 0;
  const LobeChoice c = lobe_choice(b, p);
  float pdf = 0;
  if (p.spec_trans > 0) {
    const V3f m = thin_half_vector(wo_up, wi_t);
    const float jacobian = 1 / std::fabs(4 * dot(V3f(wi_t.x, wi_t.y, std::fabs(wi_t.z)), m));
    if (sees_microfacet(m, wo_up, wi_t, reflection))
      pdf += (reflection ? c.specular_reflection * visible_normal_pdf(p.reflection, wo_up, m)
                         : c.specular_transmission * visible_normal_pdf(p.transmission, wo_up, m)) *
             jacobian;
  }
  pdf += reflection ? c.diffuse_reflection * cosine_hemisphere_pdf(wi_t.z)
                    : c.diffuse_transmission * cosine_hemisphere_pdf(-wi_t.z);
  return pdf;
}

}  // namespace

Color eval(const PrincipledThinBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return eval_at(b, params_at(b, uv), wo, wi);
}

float pdf(const PrincipledThinBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return pdf_at(b, params_at(b, uv), wo, wi);
}

std::optional<BsdfSample> sample(const PrincipledThinBsdf& b, const V3f& wo,
                                 const TextureCoords& uv, const V2f& u, float u_lobe) {
  if (wo.z == 0) return std::nullopt;
  const Params p = params_at(b, uv);
  const float side = wo.z > 0 ? 1.0f : -1.0f;
  const V3f wo_up = wo * side;
  const LobeChoice c = lobe_choice(b, p);
  V3f wi;  // on wo's side of the sheet, turned up
  if (u_lobe < c.specular_reflection) {
    const V3f m = sample_visible_normal(p.reflection, wo_up, u);
    wi = reflect(wo_up, m);
    if (!(wi.z > 0) || !sees_microfacet(m, wo_up, wi, true)) return std::nullopt;
  } else if (u_lobe < c.specular_reflection + c.specular_transmission) {
    // Reflected by a microfacet of the rougher lobe, then mirrored through the sheet.
    const V3f m = sample_visible_normal(p.transmission, wo_up, u);
    wi = reflect(wo_up, m);
    wi.z = -wi.z;
    if (!(wi.z < 0) || !sees_microfacet(m, wo_up, wi, false)) return std::nullopt;
  } else if (u_lobe < c.specular_reflection + c.specular_transmission + c.diffuse_reflection) {
    wi = sample_cosine_hemisphere(u);
  } else {
    wi = -sample_cosine_hemisphere(u);
  }
  wi *= side;
  const float pdf = pdf_at(b, p, wo, wi);
  if (!(pdf > 0)) return std::nullopt;
  const Color weight = eval_at(b, p, wo, wi) * (std::fabs(wi.z) / pdf);
  if (is_black(weight)) return std::nullopt;
  return BsdfSample{wi, weight, pdf, false};
}

}  // namespace darkroom
