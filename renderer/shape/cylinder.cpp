// Mitsuba's cylinder: an open tube (no caps), visible from inside and outside.
#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

bool intersect_cylinder(const Cylinder& c, const V3f& o, const V3f& d, float t_max, float& t) {
  // In the cylinder's frame, the quadratic in (x, y) only, in double with stable roots.
  const double oc[3] = {double(o.x) - c.p0.x, double(o.y) - c.p0.y, double(o.z) - c.p0.z};
  const double ax[3] = {c.axis.x, c.axis.y, c.axis.z};
  const double dd[3] = {d.x, d.y, d.z};
  const double o_axial = oc[0] * ax[0] + oc[1] * ax[1] + oc[2] * ax[2];
  const double d_axial = dd[0] * ax[0] + dd[1] * ax[1] + dd[2] * ax[2];
  double op[3], dp[3];  // perpendicular to the axis
  for (int k = 0; k < 3; ++k) {
    op[k] = oc[k] - o_axial * ax[k];
    dp[k] = dd[k] - d_axial * ax[k];
  }
  const double a = dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2];
  const double b = op[0] * dp[0] + op[1] * dp[1] + op[2] * dp[2];
  const double cc = op[0] * op[0] + op[1] * op[1] + op[2] * op[2] - double(c.radius) * c.radius;
  const double disc = b * b - a * cc;
  if (!(a > 0) || disc < 0) return false;
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  double roots[2] = {q / a, q != 0 ? cc / q : q / a};
  if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  for (double root : roots) {
    if (!(root > 0 && root < t_max)) continue;
    const double z = o_axial + root * d_axial;
    if (z < 0 || z > c.length) continue;
    t = float(root);
    return true;
  }
  return false;
}

SurfacePoint cylinder_surface(const Cylinder& c, const V3f& near_point, bool flip) {
  SurfacePoint sp;
  const V3f rel = near_point - c.p0;
  const float z = std::clamp(dot(rel, c.axis), 0.0f, c.length);
  V3f radial = rel - c.axis * dot(rel, c.axis);
  const float len = radial.length();
  const V3f n = len > 0 ? radial / len : c.x_axis;
  sp.p = c.p0 + c.axis * z + n * c.radius;  // re-projected onto the surface
  sp.ng = flip ? -n : n;
  sp.ns = sp.ng;
  // Mitsuba's cylinder parameterisation: u = phi / 2 pi, v = height along the axis in [0, 1].
  const V3f y_axis = cross(c.axis, c.x_axis);
  float phi = std::atan2(dot(n, y_axis), dot(n, c.x_axis));
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(phi / (2 * kPi), c.length > 0 ? z / c.length : 0);
  return sp;
}

SurfacePoint sample_cylinder(const Cylinder& c, const V2f& u, bool flip) {
  const float phi = 2 * kPi * u.y;
  const V3f y_axis = cross(c.axis, c.x_axis);
  const V3f n = c.x_axis * std::cos(phi) + y_axis * std::sin(phi);
  return cylinder_surface(c, c.p0 + c.axis * (u.x * c.length) + n * c.radius, flip);
}

}  // namespace darkroom
