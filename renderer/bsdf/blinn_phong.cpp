// Normalised Blinn-Phong, sampled through the half vector: h with pdf (n + 1)/(2 pi) (n.h)^n,
// wi = reflect(wo, h), and pdf(wi) = pdf(h) / (4 wo.h) (the Jacobian of the reflection map,
// Walter et al. 2007 eq. 14).
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {
float normalisation(float n) { return (n + 2) / (4 * kPi * (2 - std::exp2(-n / 2))); }
}  // namespace

Color eval(const BlinnPhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  V3f h = normalize(wo + wi);
  Color f = schlick_fresnel(eval_texture(b.reflectance, uv), dot(h, wo));
  return f * (normalisation(b.exponent) * std::pow(std::max(0.0f, h.z), b.exponent));
}

float pdf(const BlinnPhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  V3f h = normalize(wo + wi);
  float wo_h = dot(wo, h);
  if (h.z <= 0 || wo_h <= 0) return 0;
  float pdf_h = (b.exponent + 1) / (2 * kPi) * std::pow(h.z, b.exponent);
  return pdf_h / (4 * wo_h);
}

std::optional<BsdfSample> sample(const BlinnPhongBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float) {
  V3f h = spherical_direction(std::pow(u.x, 1 / (b.exponent + 1)), 2 * kPi * u.y);
  if (dot(wo, h) <= 0) return std::nullopt;
  V3f wi = reflect(wo, h);
  if (wi.z <= 0) return std::nullopt;
  float p = pdf(b, wo, wi, uv);
  if (p <= 0) return std::nullopt;
  return BsdfSample{wi, eval(b, wo, wi, uv) * (wi.z / p), p, false};
}

}  // namespace darkroom
