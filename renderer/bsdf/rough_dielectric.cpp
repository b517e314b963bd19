// Rough dielectric (Mitsuba 3's `roughdielectric`): Walter et al. 2007, "Microfacet Models for
// Refraction through Rough Surfaces". Reflection f_r = F D G / (4 |cos_o cos_i|) (eq. 20);
// transmission (eq. 21) f_t = |wo.m| |wi.m| (1 - F) D G eta^2 / (|cos_o cos_i| (wo.m + eta wi.m)^2)
// times Mitsuba's radiance scaling 1/eta^2, with eta = eta_it and the generalised half vector
// m = +-(wo + eta wi) (eq. 16). A visible normal of wo is drawn and reflection or refraction
// through it chosen by F(wo.m); the Jacobians are eq. 14 and 17, and the sample weight reduces
// to G1(wi, m) (times 1/eta^2 for refraction).
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

// The half vector of (wo, wi), on the side of the macro normal, and eta_it for wo's side.
struct HalfVector {
  V3f m;
  float eta_it;
  bool reflection;
};

HalfVector half_vector(const RoughDielectricBsdf& b, const V3f& wo, const V3f& wi) {
  HalfVector h;
  h.reflection = wo.z * wi.z > 0;
  h.eta_it = wo.z > 0 ? b.eta : 1 / b.eta;
  h.m = normalize(wo + wi * (h.reflection ? 1.0f : h.eta_it));
  if (h.m.z < 0) h.m = -h.m;
  return h;
}

// |d wi / d m|^-1: the density factor from m to wi (Walter et al. 2007, eq. 14 and 17).
float half_vector_jacobian(const HalfVector& h, const V3f& wo, const V3f& wi) {
  const float wi_m = dot(wi, h.m);
  if (h.reflection) return 1 / (4 * std::fabs(wi_m));
  const float denom = dot(wo, h.m) + h.eta_it * wi_m;
  return h.eta_it * h.eta_it * std::fabs(wi_m) / (denom * denom);
}

}  // namespace

Color eval(const RoughDielectricBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const HalfVector h = half_vector(b, wo, wi);
  const float g = smith_g1(d, wo, h.m) * smith_g1(d, wi, h.m);
  if (g == 0) return Color(0);
  const float dm = microfacet_d(d, h.m);
  const float f = fresnel_dielectric(dot(wo, h.m), b.eta).reflectance;
  const float cos_o = std::fabs(wo.z), cos_i = std::fabs(wi.z);
  if (h.reflection)
    return eval_texture(b.specular_reflectance, uv) * (f * dm * g / (4 * cos_o * cos_i));
  const float wo_m = dot(wo, h.m), wi_m = dot(wi, h.m);
  const float denom = wo_m + h.eta_it * wi_m;
  // eta^2 of eq. 21 cancelled by the radiance scaling 1 / eta^2.
  const float value = std::fabs(wo_m * wi_m) * (1 - f) * dm * g / (cos_o * cos_i * denom * denom);
  return eval_texture(b.specular_transmittance, uv) * value;
}

float pdf(const RoughDielectricBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const HalfVector h = half_vector(b, wo, wi);
  // Both directions must see the microfacet from their own side (as smith_g1 demands).
  if (dot(wo, h.m) * wo.z <= 0 || dot(wi, h.m) * wi.z <= 0) return 0;
  const float f = fresnel_dielectric(dot(wo, h.m), b.eta).reflectance;
  const V3f w_up = wo.z > 0 ? wo : -wo;
  const float p_m = visible_normal_pdf(d, w_up, h.m);
  return p_m * (h.reflection ? f : 1 - f) * half_vector_jacobian(h, wo, wi);
}

std::optional<BsdfSample> sample(const RoughDielectricBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const V3f w_up = wo.z > 0 ? wo : -wo;
  const V3f m = sample_visible_normal(d, w_up, u);
  const float p_m = visible_normal_pdf(d, w_up, m);
  if (!(p_m > 0)) return std::nullopt;
  const DielectricFresnel f = fresnel_dielectric(dot(wo, m), b.eta);
  BsdfSample s;
  HalfVector h{m, wo.z > 0 ? b.eta : 1 / b.eta, u_lobe < f.reflectance};
  if (h.reflection) {
    s.wi = reflect(wo, m);
    if (s.wi.z * wo.z <= 0) return std::nullopt;
    s.weight = eval_texture(b.specular_reflectance, uv);
    s.pdf = p_m * f.reflectance * half_vector_jacobian(h, wo, s.wi);
  } else {
    s.wi = normalize(refract(wo, m, f.cos_t, f.eta_ti));
    if (s.wi.z * wo.z >= 0) return std::nullopt;
    s.weight = eval_texture(b.specular_transmittance, uv) * (f.eta_ti * f.eta_ti);
    s.pdf = p_m * (1 - f.reflectance) * half_vector_jacobian(h, wo, s.wi);
  }
  s.weight *= smith_g1(d, s.wi, m);
  if (!(s.pdf > 0) || is_black(s.weight)) return std::nullopt;
  return s;
}

}  // namespace darkroom
