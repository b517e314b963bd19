// The frame a BSDF is evaluated in at a surface point: Mitsuba's sh_frame (interaction.h),
// z = the shading normal, x = dp/du made orthogonal to it (Gram-Schmidt), y = z cross x, or the
// normal's Duff et al. basis where dp/du is zero or along the normal. Only models whose lobes
// turn about the normal (anisotropic roughness, normal and bump maps) see which x it is; the
// others keep the normal's basis, which needs no tangent, so that their renders stay as they
// were.
#pragma once

#include "renderer/bsdf/bsdf.h"
#include "renderer/scene.h"

namespace darkroom {

struct ShadingFrame {
  Frame frame;  // where the BSDF's wo and wi are expressed
  V3f to_local(const V3f& w) const { return frame.to_local(w); }
  V3f to_world(const V3f& w) const { return frame.to_world(w); }
};

// Mitsuba's sh_frame from sp's shading normal and dp/du.
Frame tangent_frame(const SurfacePoint& sp);
// True when the BSDF's value changes as the frame turns about the normal.
bool bsdf_is_anisotropic(const Bsdf& bsdf);
// The frame bsdf is evaluated in at sp, seen from wo_world (the direction back along the path).
ShadingFrame shading_frame(const Bsdf& bsdf, const SurfacePoint& sp, const V3f& wo_world);

}  // namespace darkroom
