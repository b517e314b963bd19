// Mitsuba 0.6's phong: diffuse + modified Phong (Lafortune and Willems 1994), one-sided, the
// lobe chosen by the specular sampling weight (bsdf.h). The Phong lobe's pdf is
// (n + 1) / (2 pi) cos^n(alpha) about wo's mirror direction, as in phong.cpp.
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

Color eval(const MitsubaPhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const float n = b.exponent;
  return eval_texture(b.diffuse, uv) * kInvPi +
         eval_texture(b.specular, uv) * ((n + 2) / (2 * kPi) * std::pow(phong_cos_alpha(wo, wi), n));
}

float pdf(const MitsubaPhongBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  const float n = b.exponent, w = b.specular_sampling_weight;
  const float specular = (n + 1) / (2 * kPi) * std::pow(phong_cos_alpha(wo, wi), n);
  return w * specular + (1 - w) * wi.z * kInvPi;
}

std::optional<BsdfSample> sample(const MitsubaPhongBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  V3f wi;
  if (u_lobe < b.specular_sampling_weight) {
    const float cos_a = std::pow(u.x, 1 / (b.exponent + 1));
    const Frame lobe(V3f(-wo.x, -wo.y, wo.z));
    wi = normalize(lobe.to_world(spherical_direction(cos_a, 2 * kPi * u.y)));
  } else {
    wi = sample_cosine_hemisphere(u);
  }
  if (!(wi.z > 0)) return std::nullopt;
  const float p = pdf(b, wo, wi, uv);
  if (!(p > 0)) return std::nullopt;
  return BsdfSample{wi, eval(b, wo, wi, uv) * (wi.z / p), p, false};
}

}  // namespace darkroom
