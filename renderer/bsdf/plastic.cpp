// Smooth plastic: a delta coat lobe F(wo) * specular over a diffuse base
// rho/pi (1 - F(wi)) (1 - F(wo)). The coat is chosen with probability F(wo), the base otherwise.
#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

// Scalar Schlick Fresnel of the dielectric coat, F0 = ((eta - 1) / (eta + 1))^2.
float coat_fresnel(const PlasticBsdf& b, float cos_theta) {
  float r0 = (b.eta - 1) / (b.eta + 1);
  return schlick_fresnel(Color(r0 * r0), cos_theta).x;
}

}  // namespace

float plastic_specular_probability(const PlasticBsdf& b, float cos_wo) {
  return coat_fresnel(b, cos_wo);
}

Color eval(const PlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return eval_texture(b.diffuse, uv) *
         (kInvPi * (1 - coat_fresnel(b, wi.z)) * (1 - coat_fresnel(b, wo.z)));
}

float pdf(const PlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  return (1 - plastic_specular_probability(b, wo.z)) * cosine_hemisphere_pdf(wi.z);
}

std::optional<BsdfSample> sample(const PlasticBsdf& b, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe) {
  float p_specular = plastic_specular_probability(b, wo.z);
  if (u_lobe < p_specular) {
    // weight = F(wo) specular / P(coat) = specular
    return BsdfSample{V3f(-wo.x, -wo.y, wo.z), b.specular, p_specular, true};
  }
  V3f wi = sample_cosine_hemisphere(u);
  if (wi.z <= 0) return std::nullopt;
  // weight = f cos / ((1 - F(wo)) cos / pi) = rho (1 - F(wi))
  Color weight = eval_texture(b.diffuse, uv) * (1 - coat_fresnel(b, wi.z));
  return BsdfSample{wi, weight, (1 - p_specular) * cosine_hemisphere_pdf(wi.z), false};
}

}  // namespace darkroom
