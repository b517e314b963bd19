// Smooth conductor (Mitsuba 3's `conductor`): a delta mirror lobe weighted by the exact
// conductor Fresnel reflectance of the complex IOR, per RGB channel.
#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"

namespace darkroom {

Color eval(const ConductorBsdf&, const V3f&, const V3f&, const TextureCoords&) { return Color(0); }

float pdf(const ConductorBsdf&, const V3f&, const V3f&, const TextureCoords&) { return 0; }

std::optional<BsdfSample> sample(const ConductorBsdf& b, const V3f& wo, const TextureCoords& uv, const V2f&,
                                 float) {
  Color weight = eval_texture(b.specular_reflectance, uv) * fresnel_conductor(wo.z, b.eta, b.k);
  return BsdfSample{V3f(-wo.x, -wo.y, wo.z), weight, 1, true};
}

}  // namespace darkroom
