// Mitsuba 3's normalmap (normalmap.cpp): the normal n = 2 rgb - 1 of the texture, in the
// unperturbed shading frame (x along dp/du), flipped about it when wo cannot see it, normalised;
// the tangent is x made orthogonal to n.
#include <cmath>

#include "renderer/bsdf/shading_frame.h"

namespace darkroom {

Frame normal_map_frame(const NormalMap& map, const SurfacePoint& sp, const V3f& wo,
                       bool flip_invalid_normals) {
  V3f n = eval_texture(map.normals, sp.texture_coords()) * 2.0f - V3f(1);
  if (flip_invalid_normals) n = flip_invalid_normal(n, wo);
  const float length = n.length();
  if (!(length > 0) || !std::isfinite(length)) return Frame();
  n /= length;
  return frame_of_normal_and_tangent(n, V3f(1, 0, 0) - n * n.x);
}

}  // namespace darkroom
