// A perfect mirror: a single delta lobe in the mirror direction, reflectance from Schlick's
// Fresnel with F0 = the reflectance parameter (torrey's definition).
#include "renderer/bsdf/bsdf.h"
#include "renderer/sampling.h"

namespace darkroom {

Color eval(const MirrorBsdf&, const V3f&, const V3f&, const TextureCoords&) { return Color(0); }

float pdf(const MirrorBsdf&, const V3f&, const V3f&, const TextureCoords&) { return 0; }

std::optional<BsdfSample> sample(const MirrorBsdf& b, const V3f& wo, const TextureCoords& uv, const V2f&,
                                 float) {
  V3f wi(-wo.x, -wo.y, wo.z);
  return BsdfSample{wi, schlick_fresnel(eval_texture(b.reflectance, uv), wo.z), 1, true};
}

}  // namespace darkroom
