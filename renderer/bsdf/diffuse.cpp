// Lambertian reflection, sampled with the cosine-weighted hemisphere (the exact importance
// function: weight = rho).
#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

Color eval(const DiffuseBsdf& b, const V3f&, const V3f&, const TextureCoords& uv) {
  return eval_texture(b.reflectance, uv) * kInvPi;
}

float pdf(const DiffuseBsdf&, const V3f&, const V3f& wi, const TextureCoords&) {
  return cosine_hemisphere_pdf(wi.z);
}

std::optional<BsdfSample> sample(const DiffuseBsdf& b, const V3f&, const TextureCoords& uv, const V2f& u,
                                 float) {
  V3f wi = sample_cosine_hemisphere(u);
  if (wi.z <= 0) return std::nullopt;
  return BsdfSample{wi, eval_texture(b.reflectance, uv), cosine_hemisphere_pdf(wi.z), false};
}

}  // namespace darkroom
