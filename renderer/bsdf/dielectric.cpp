// Smooth dielectric (Mitsuba 3's `dielectric`): one delta lobe each for reflection and refraction,
// chosen with the Fresnel reflectance itself, so that the weights are the colour factors alone
// (times 1/eta_it^2 for refraction: radiance is compressed into the smaller solid angle of the
// denser side, Veach 1997, sec. 5.2).
#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"

namespace darkroom {

Color eval(const DielectricBsdf&, const V3f&, const V3f&, const TextureCoords&) { return Color(0); }

float pdf(const DielectricBsdf&, const V3f&, const V3f&, const TextureCoords&) { return 0; }

std::optional<BsdfSample> sample(const DielectricBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f&, float u_lobe) {
  const DielectricFresnel f = fresnel_dielectric(wo.z, b.eta);
  if (u_lobe < f.reflectance)
    return BsdfSample{V3f(-wo.x, -wo.y, wo.z), eval_texture(b.specular_reflectance, uv),
                      f.reflectance, true};
  const V3f wi(-f.eta_ti * wo.x, -f.eta_ti * wo.y, f.cos_t);
  return BsdfSample{normalize(wi),
                    eval_texture(b.specular_transmittance, uv) * (f.eta_ti * f.eta_ti),
                    1 - f.reflectance, true};
}

}  // namespace darkroom
