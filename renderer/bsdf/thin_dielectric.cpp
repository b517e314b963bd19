// Thin dielectric sheet (Mitsuba 3's `thindielectric`): light reflected by either face, or
// passing through both after any number of internal bounces, leaves with R' = 2R / (1 + R)
// reflected (R + T^2 R (1 + R^2 + R^4 + ...), T = 1 - R) and 1 - R' transmitted undeflected.
// Both lobes are delta; the transmitted one has no radiance scaling (it leaves into the medium
// it came from).
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"

namespace darkroom {

Color eval(const ThinDielectricBsdf&, const V3f&, const V3f&, const TextureCoords&) { return Color(0); }

float pdf(const ThinDielectricBsdf&, const V3f&, const V3f&, const TextureCoords&) { return 0; }

std::optional<BsdfSample> sample(const ThinDielectricBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f&, float u_lobe) {
  float r = fresnel_dielectric(std::fabs(wo.z), b.eta).reflectance;
  r *= 2 / (1 + r);
  if (u_lobe < r)
    return BsdfSample{V3f(-wo.x, -wo.y, wo.z), eval_texture(b.specular_reflectance, uv), r, true};
  return BsdfSample{-wo, eval_texture(b.specular_transmittance, uv), 1 - r, true};
}

}  // namespace darkroom
