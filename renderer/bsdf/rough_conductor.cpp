// Rough conductor (Mitsuba 3's `roughconductor`): f = F(wo.m) D(m) G1(wo) G1(wi) / (4 cos_o cos_i)
// with m the half vector (Walter et al. 2007, eq. 20). Normals are drawn from the visible normals
// of wo, so pdf(wi) = D_wo(m) / (4 wi.m) (the reflection Jacobian, Walter et al. eq. 14) and the
// sample weight reduces to F G1(wi, m).
#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/sampling.h"

namespace darkroom {

Color eval(const RoughConductorBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const V3f m = normalize(wo + wi);
  const float g = smith_g1(d, wo, m) * smith_g1(d, wi, m);
  if (g == 0) return Color(0);
  const Color f = fresnel_conductor(dot(wo, m), b.eta, b.k);
  return eval_texture(b.specular_reflectance, uv) * f *
         (microfacet_d(d, m) * g / (4 * wo.z * wi.z));
}

float pdf(const RoughConductorBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const V3f m = normalize(wo + wi);
  const float wi_m = dot(wi, m);
  if (wi_m <= 0) return 0;
  return visible_normal_pdf(d, wo, m) / (4 * wi_m);
}

std::optional<BsdfSample> sample(const RoughConductorBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float) {
  const Microfacet d = microfacet_at(b.roughness, uv);
  const V3f m = sample_visible_normal(d, wo, u);
  const float wo_m = dot(wo, m);
  if (wo_m <= 0) return std::nullopt;
  const V3f wi = reflect(wo, m);
  if (wi.z <= 0) return std::nullopt;
  const float p = visible_normal_pdf(d, wo, m) / (4 * wo_m);
  if (!(p > 0)) return std::nullopt;
  const Color weight = eval_texture(b.specular_reflectance, uv) *
                       fresnel_conductor(wo_m, b.eta, b.k) * smith_g1(d, wi, m);
  return BsdfSample{wi, weight, p, false};
}

}  // namespace darkroom
