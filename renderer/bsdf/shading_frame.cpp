#include "renderer/bsdf/shading_frame.h"

#include <cmath>

namespace darkroom {

Frame tangent_frame(const SurfacePoint& sp) {
  const V3f& n = sp.ns;
  const V3f s = sp.dpdu - n * dot(n, sp.dpdu);
  const float length2 = dot(s, s);
  // dp/du zero (a shape without one) or along the normal: no direction to follow.
  if (!(length2 > 1e-12f * dot(sp.dpdu, sp.dpdu)) || !std::isfinite(length2)) return Frame(n);
  Frame f;
  f.n = n;
  f.s = s / std::sqrt(length2);
  f.t = cross(n, f.s);
  return f;
}

bool bsdf_is_anisotropic(const Bsdf& bsdf) {
  if (const auto* blend = std::get_if<BlendBsdf>(&bsdf.model))
    return bsdf_is_anisotropic(*blend->first) || bsdf_is_anisotropic(*blend->second);
  return std::visit(
      [](const auto& m) {
        if constexpr (requires { m.roughness.anisotropic; })
          return m.roughness.anisotropic;
        else if constexpr (requires { m.anisotropic_given; })
          return m.anisotropic_given;
        else
          return false;
      },
      bsdf.model);
}

ShadingFrame shading_frame(const Bsdf& bsdf, const SurfacePoint& sp, const V3f& /*wo_world*/) {
  ShadingFrame f;
  f.frame = bsdf_is_anisotropic(bsdf) ? tangent_frame(sp) : Frame(sp.ns);
  return f;
}

}  // namespace darkroom
