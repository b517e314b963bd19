#include "renderer/bsdf/shading_frame.h"

#include <algorithm>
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
  if (bsdf.perturbation) return true;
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

Frame frame_of_normal_and_tangent(const V3f& n, const V3f& s) {
  if (!(s.length() > 0)) return Frame(n);
  Frame f;
  f.n = n;
  f.s = normalize(s);
  f.t = cross(n, f.s);
  return f;
}

V3f flip_invalid_normal(const V3f& n, const V3f& wo) {
  return wo.z * dot(wo, n) <= 0 ? V3f(-n.x, -n.y, n.z) : n;
}

float ShadingFrame::perturbed_weight(const V3f& wi) const {
  const float cos_base = dot(wi, base_normal), cos_perturbed = dot(wi, frame.n);
  if (!(cos_base * cos_perturbed > 0)) return 0;
  if (!shadowing) return 1;
  const float alpha2 = std::min(0.125f * normal_tan2, 1.0f);
  if (!(alpha2 > 0)) return 1;  // an unperturbed normal (and no 0 * inf at grazing wi)
  const float cos2 = cos_base * cos_base / dot(wi, wi);
  // Rounding can put cos2 past 1: tan^2 is then 0, not slightly negative.
  const float tan2 = std::max(1 - cos2, 0.0f) / cos2;
  return 2 / (1 + std::sqrt(1 + alpha2 * tan2));
}

ShadingFrame shading_frame(const Bsdf& bsdf, const SurfacePoint& sp, const V3f& wo_world) {
  ShadingFrame f;
  if (!bsdf.perturbation) {
    f.frame = bsdf_is_anisotropic(bsdf) ? tangent_frame(sp) : Frame(sp.ns);
    return f;
  }
  const ShadingPerturbation& p = *bsdf.perturbation;
  const Frame base = tangent_frame(sp);
  const V3f wo = base.to_local(wo_world);
  const Frame local =
      std::holds_alternative<BumpMap>(p.map)
          ? bump_map_frame(std::get<BumpMap>(p.map), sp, base, wo, p.flip_invalid_normals)
          : normal_map_frame(std::get<NormalMap>(p.map), sp, wo, p.flip_invalid_normals);
  f.frame.s = base.to_world(local.s);
  f.frame.t = base.to_world(local.t);
  f.frame.n = base.to_world(local.n);
  f.perturbed = true;
  f.shadowing = p.shadowing;
  f.base_normal = base.n;
  const float c2 = local.n.z * local.n.z;
  // local.n is unit only to rounding: a c2 just past 1 would make tan^2 negative and the
  // shadowing term NaN at grazing wi (seen on a bump-mapped sphere).
  f.normal_tan2 = c2 > 0 ? std::max(1 - c2, 0.0f) / c2 : kInfinity;
  return f;
}

}  // namespace darkroom
