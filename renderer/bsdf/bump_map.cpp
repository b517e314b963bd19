// Mitsuba 3's bumpmap (bumpmap.cpp): the surface p + h n displaced along the shading normal n
// by the height h = scale * texture has the tangents dp/du + n (dh/du - n.dp/du) and
// dp/dv + n (dh/dv - n.dp/dv) (the tangents' components along n replaced by the height's
// slope); the shading normal is their cross product on the side of the geometric normal. The
// tangent is dp/du made orthogonal to it. (Mitsuba takes that last step with the normal in the
// shading frame and dp/du in world space; here both are in the shading frame. Only an
// anisotropic model under a bump map sees the difference.)
#include <cmath>

#include "renderer/bsdf/shading_frame.h"

namespace darkroom {

Frame bump_map_frame(const BumpMap& map, const SurfacePoint& sp, const Frame& base, const V3f& wo,
                     bool flip_invalid_normals) {
  const V2f slope = eval_texture_gradient(map.height, sp.texture_coords()) * map.scale;
  const V3f& ns = base.n;
  const V3f dpdu = sp.dpdu + ns * (slope.x - dot(ns, sp.dpdu));
  const V3f dpdv = sp.dpdv + ns * (slope.y - dot(ns, sp.dpdv));
  V3f n_world = cross(dpdu, dpdv);
  const float length = n_world.length();
  if (!(length > 0) || !std::isfinite(length)) return Frame();
  n_world /= length;
  if (dot(sp.ng, n_world) < 0) n_world = -n_world;
  V3f n = base.to_local(n_world);
  if (flip_invalid_normals) n = flip_invalid_normal(n, wo);
  const V3f dpdu_local = base.to_local(sp.dpdu);
  return frame_of_normal_and_tangent(n, dpdu_local - n * dot(n, dpdu_local));
}

}  // namespace darkroom
