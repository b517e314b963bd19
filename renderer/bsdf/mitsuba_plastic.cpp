// Mitsuba 3's smooth `plastic` (plastic.cpp there): a delta coat reflection F(wo) and a diffuse
// base transmitted through the coat twice. The base's light bounces between base and coat; the
// geometric series sums to rho / (1 - Fdr) for a base that reflects every bounce diffusely with
// the coat's internal diffuse reflectance Fdr = Fdr(1/eta) (linear), or rho / (1 - rho Fdr)
// (`nonlinear`, where the base's colour tints each bounce). The 1 / eta^2 is the radiance
// scaling out of the coat. Lobes are chosen in proportion to F(wo) mean(specular) and
// (1 - F(wo)) mean(diffuse).
#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

float mean_of(const Texture& t) {
  Color m = texture_mean(t);
  return (m.x + m.y + m.z) / 3;
}

float coat_fresnel(const MitsubaPlasticBsdf& b, float cos_theta) {
  return fresnel_dielectric(cos_theta, b.eta).reflectance;
}

Color base(const MitsubaPlasticBsdf& b, const TextureCoords& uv) {
  Color rho = eval_texture(b.diffuse, uv);
  Color internal = b.nonlinear ? rho * b.fdr_internal : Color(b.fdr_internal);
  return rho / (Color(1) - internal) / (b.eta * b.eta);
}

}  // namespace

void prepare(MitsubaPlasticBsdf& b) {
  b.fdr_internal = float(fresnel_diffuse_reflectance(1 / double(b.eta)));
  float d = mean_of(b.diffuse), s = mean_of(b.specular);
  b.specular_sampling_weight = d + s > 0 ? s / (d + s) : 0.5f;
}

float plastic_specular_probability(const MitsubaPlasticBsdf& b, float cos_wo) {
  float f = coat_fresnel(b, cos_wo);
  float p_s = f * b.specular_sampling_weight, p_d = (1 - f) * (1 - b.specular_sampling_weight);
  return p_s + p_d > 0 ? p_s / (p_s + p_d) : 0;
}

Color eval(const MitsubaPlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  return base(b, uv) * (kInvPi * (1 - coat_fresnel(b, wo.z)) * (1 - coat_fresnel(b, wi.z)));
}

float pdf(const MitsubaPlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  return (1 - plastic_specular_probability(b, wo.z)) * cosine_hemisphere_pdf(wi.z);
}

std::optional<BsdfSample> sample(const MitsubaPlasticBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  const float p_specular = plastic_specular_probability(b, wo.z);
  const float f_o = coat_fresnel(b, wo.z);
  if (u_lobe < p_specular)
    return BsdfSample{V3f(-wo.x, -wo.y, wo.z),
                      eval_texture(b.specular, uv) * (f_o / p_specular), p_specular, true};
  V3f wi = sample_cosine_hemisphere(u);
  if (wi.z <= 0) return std::nullopt;
  // weight = f cos / ((1 - p_specular) cos / pi)
  Color weight = base(b, uv) * ((1 - f_o) * (1 - coat_fresnel(b, wi.z)) / (1 - p_specular));
  return BsdfSample{wi, weight, (1 - p_specular) * cosine_hemisphere_pdf(wi.z), false};
}

}  // namespace darkroom
