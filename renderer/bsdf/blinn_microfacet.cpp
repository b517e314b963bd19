// Torrance-Sparrow microfacet reflection (Walter et al. 2007, "Microfacet Models for Refraction
// through Rough Surfaces", eq. 20) with the normalised Blinn distribution. Half vectors are
// sampled from D(h) (n.h) exactly: cos(theta_h) = u^(1 / (n + 2)).
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

float blinn_d(float n, float cos_h) {
  return cos_h > 0 ? (n + 2) / (2 * kPi) * std::pow(cos_h, n) : 0;
}

// Smith G1 for the Beckmann distribution with alpha = sqrt(2 / (n + 2)) (Walter et al. 2007,
// eq. 27, the rational approximation; the Blinn-Beckmann correspondence is their section 5.2).
float smith_g1(float n, const V3f& w) {
  float cos_t = w.z;
  if (cos_t <= 0) return 0;
  float tan_t = std::sqrt(std::max(0.0f, 1 - cos_t * cos_t)) / cos_t;
  if (tan_t == 0) return 1;
  float alpha = std::sqrt(2 / (n + 2));
  float a = 1 / (alpha * tan_t);
  if (a >= 1.6f) return 1;
  return (3.535f * a + 2.181f * a * a) / (1 + 2.276f * a + 2.577f * a * a);
}

}  // namespace

Color eval(const BlinnMicrofacetBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  V3f h = normalize(wo + wi);
  Color f = schlick_fresnel(eval_texture(b.reflectance, uv), dot(h, wo));
  float g = smith_g1(b.exponent, wo) * smith_g1(b.exponent, wi);
  return f * (blinn_d(b.exponent, h.z) * g / (4 * wo.z * wi.z));
}

float pdf(const BlinnMicrofacetBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  V3f h = normalize(wo + wi);
  float wo_h = dot(wo, h);
  if (wo_h <= 0) return 0;
  return blinn_d(b.exponent, h.z) * h.z / (4 * wo_h);
}

std::optional<BsdfSample> sample(const BlinnMicrofacetBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float) {
  V3f h = spherical_direction(std::pow(u.x, 1 / (b.exponent + 2)), 2 * kPi * u.y);
  if (dot(wo, h) <= 0) return std::nullopt;
  V3f wi = reflect(wo, h);
  if (wi.z <= 0) return std::nullopt;
  float p = pdf(b, wo, wi, uv);
  if (p <= 0) return std::nullopt;
  return BsdfSample{wi, eval(b, wo, wi, uv) * (wi.z / p), p, false};
}

}  // namespace darkroom
