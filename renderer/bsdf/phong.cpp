// Modified Phong (Lafortune and Willems 1994, "Using the Modified Phong Reflectance Model for
// Physically Based Rendering"), sampled from the cos^n lobe around the mirror direction:
// pdf = (n + 1) / (2 pi) cos^n(alpha). Lobe directions below the horizon are rejected (the
// sample fails: unbiased, the pdf just integrates to less than 1 at grazing wo).
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

Color eval(const PhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  float n = b.exponent;
  return eval_texture(b.reflectance, uv) *
         ((n + 2) / (2 * kPi) * std::pow(phong_cos_alpha(wo, wi), n));
}

float pdf(const PhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  float n = b.exponent;
  return (n + 1) / (2 * kPi) * std::pow(phong_cos_alpha(wo, wi), n);
}

std::optional<BsdfSample> sample(const PhongBsdf& b, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float) {
  float cos_a = std::pow(u.x, 1 / (b.exponent + 1));
  Frame lobe(V3f(-wo.x, -wo.y, wo.z));
  V3f wi = normalize(lobe.to_world(spherical_direction(cos_a, 2 * kPi * u.y)));
  if (wi.z <= 0) return std::nullopt;
  float p = pdf(b, wo, wi, uv);
  if (p <= 0) return std::nullopt;
  return BsdfSample{wi, eval(b, wo, wi, uv) * (wi.z / p), p, false};
}

}  // namespace darkroom
