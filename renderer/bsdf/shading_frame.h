// The frame a BSDF is evaluated in at a surface point: Mitsuba's sh_frame (interaction.h),
// z = the shading normal, x = dp/du made orthogonal to it (Gram-Schmidt), y = z cross x, or the
// normal's Duff et al. basis where dp/du is zero or along the normal. Only models whose lobes
// turn about the normal (anisotropic roughness, normal and bump maps) see which x it is; the
// others keep the normal's basis, which needs no tangent, so that their renders stay as they
// were.
//
// A bump or normal map (Mitsuba 3's bumpmap.cpp and normalmap.cpp) tilts that frame. The BSDF is
// then evaluated in the tilted frame, and its value for a direction wi is multiplied by
// weight(wi): 0 where wi lies on opposite sides of the unperturbed and the perturbed normal,
// else Estevez et al. 2019's shadowing term ("A Microfacet-Based Shadowing Function to Solve the
// Bump Terminator Problem", Ray Tracing Gems ch. 12): G = 2 / (1 + sqrt(1 + a^2 tan^2 theta_i)),
// a^2 = min(tan^2 theta_n / 8, 1), theta_n the perturbed normal's angle to the unperturbed one,
// theta_i wi's.
#pragma once

#include "renderer/bsdf/bsdf.h"
#include "renderer/scene.h"

namespace darkroom {

struct ShadingFrame {
  Frame frame;  // where the BSDF's wo and wi are expressed
  bool perturbed = false;
  bool shadowing = false;
  V3f base_normal{0, 0, 1};  // perturbed: the unperturbed shading normal
  float normal_tan2 = 0;     // perturbed: tan^2 of the perturbed normal's angle to it
  V3f to_local(const V3f& w) const { return frame.to_local(w); }
  V3f to_world(const V3f& w) const { return frame.to_world(w); }
  // The factor on the BSDF's value (and sampled weight) for the world direction wi: 1 unless
  // perturbed.
  float weight(const V3f& wi) const { return perturbed ? perturbed_weight(wi) : 1.0f; }
  float perturbed_weight(const V3f& wi) const;
};

// Mitsuba's sh_frame from sp's shading normal and dp/du.
Frame tangent_frame(const SurfacePoint& sp);
// True when the BSDF's value changes as the frame turns about the normal.
bool bsdf_is_anisotropic(const Bsdf& bsdf);
// The frame bsdf is evaluated in at sp, seen from wo_world (the direction back along the path).
ShadingFrame shading_frame(const Bsdf& bsdf, const SurfacePoint& sp, const V3f& wo_world);

// The tilted frame of a bump map (bump_map.cpp) or a normal map (normal_map.cpp) in the
// coordinates of `base`, the unperturbed frame at sp; wo in those coordinates (for Mitsuba's
// flip_invalid_normals). The identity where the map gives no normal (a degenerate one).
Frame bump_map_frame(const BumpMap& map, const SurfacePoint& sp, const Frame& base, const V3f& wo,
                     bool flip_invalid_normals);
Frame normal_map_frame(const NormalMap& map, const SurfacePoint& sp, const V3f& wo,
                       bool flip_invalid_normals);
// The frame of the unit normal n whose tangent is s (already orthogonal to n), normalised; n's
// own basis where s is zero (the normal along the tangent's direction: any tangent will do).
Frame frame_of_normal_and_tangent(const V3f& n, const V3f& s);
// Mitsuba's flip_invalid_normals: a normal n (base coordinates) that wo does not see from wo's
// side is mirrored about the base normal, (x, y, z) -> (-x, -y, z).
V3f flip_invalid_normal(const V3f& n, const V3f& wo);

}  // namespace darkroom
