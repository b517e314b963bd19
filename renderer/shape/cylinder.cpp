// Mitsuba's cylinder: an open tube (no caps), visible from inside and outside. Circular tubes
// are intersected around their axis in world space; any other affine image of the unit tube in
// the unit tube's space (Mitsuba 3, src/shapes/cylinder.cpp: the ray taken to object space).
#include <cassert>
#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

namespace {

// The nearest root t in (0, t_max) of a t^2 + 2 b t + cc = 0 (a ray against a tube, in double
// with stable roots) whose height o_axial + t d_axial along the axis lies in [0, length].
bool nearest_tube_root(double a, double b, double cc, double o_axial, double d_axial,
                       double length, float t_max, float& t) {
  const double disc = b * b - a * cc;
  if (!(a > 0) || disc < 0) return false;
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  double roots[2] = {q / a, q != 0 ? cc / q : q / a};
  if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  for (double root : roots) {
    if (!(root > 0 && root < t_max)) continue;
    const double z = o_axial + root * d_axial;
    if (z < 0 || z > length) continue;
    t = float(root);
    return true;
  }
  return false;
}

// Whether the columns x, y, z of a linear map make circles of the unit tube's cross-sections:
// x and y of one length, all three orthogonal (1e-4 relative, as shapes' similarity check).
bool circular_columns(const V3f& x, const V3f& y, const V3f& z) {
  const float lx = x.length(), ly = y.length(), lz = z.length();
  const float tolerance = 1e-4f;
  return std::fabs(lx - ly) <= tolerance * lx && std::fabs(dot(x, y)) <= tolerance * lx * ly &&
         std::fabs(dot(x, z)) <= tolerance * lx * lz && std::fabs(dot(y, z)) <= tolerance * ly * lz;
}

}  // namespace

std::optional<Cylinder> make_cylinder(const V3f& p0, const V3f& p1, float radius,
                                      const M44f& to_world) {
  const V3f d = p1 - p0;
  const float length = d.length();
  if (!(length > 0) || !(radius > 0)) return std::nullopt;
  // Mitsuba's object frame: translate(p0) to_frame(Frame(d / length)) scale(r, r, length).
  const Frame frame(d / length);
  Cylinder c;
  c.p0 = transform_point(to_world, p0);
  const V3f axis = transform_point(to_world, p1) - c.p0;
  const V3f x = transform_vector(to_world, frame.s * radius),
            y = transform_vector(to_world, frame.t * radius);
  c.length = axis.length();
  if (!(c.length > 0) || !(x.length() > 0) || !(y.length() > 0)) return std::nullopt;
  c.axis = axis / c.length;
  c.x_axis = normalize(x);
  c.y_axis = normalize(y);
  c.radius = x.length();
  c.circular = circular_columns(x, y, axis);
  // Row vectors: the unit tube's (1, 0, 0), (0, 1, 0), (0, 0, 1) and origin go to x, y, axis, p0.
  c.to_world = M44f(x.x, x.y, x.z, 0, y.x, y.y, y.z, 0, axis.x, axis.y, axis.z, 0, c.p0.x, c.p0.y,
                    c.p0.z, 1);
  if (!(std::fabs(c.to_world.determinant()) > 0)) return std::nullopt;
  c.to_object = c.to_world.inverse();
  return c;
}

void cylinder_bounds(const Cylinder& c, V3f& lo, V3f& hi) {
  const V3f p1 = c.p0 + c.axis * c.length;
  for (int k = 0; k < 3; ++k) {
    // The end circles' extent along world axis k: r for a circular tube; for an ellipse of
    // half-axes x, y (the columns of to_world) sqrt(x_k^2 + y_k^2), Mitsuba's bound.
    const float extent =
        c.circular ? c.radius : std::hypot(c.to_world[0][k], c.to_world[1][k]);
    lo[k] = std::min(c.p0[k], p1[k]) - extent;
    hi[k] = std::max(c.p0[k], p1[k]) + extent;
  }
}

bool intersect_cylinder(const Cylinder& c, const V3f& o, const V3f& d, float t_max, float& t) {
  if (!c.circular) {
    // The unit tube x^2 + y^2 = 1, 0 <= z <= 1: an affine map keeps the ray parameter t.
    const V3f lo = transform_point(c.to_object, o), ld = transform_vector(c.to_object, d);
    const double ox = lo.x, oy = lo.y, dx = ld.x, dy = ld.y;
    return nearest_tube_root(dx * dx + dy * dy, ox * dx + oy * dy, ox * ox + oy * oy - 1, lo.z,
                             ld.z, 1, t_max, t);
  }
  // In the cylinder's frame, the quadratic in (x, y) only.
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
  return nearest_tube_root(a, b, cc, o_axial, d_axial, c.length, t_max, t);
}

SurfacePoint cylinder_surface(const Cylinder& c, const V3f& near_point, bool flip) {
  SurfacePoint sp;
  if (!c.circular) {
    // Mitsuba's: the local point re-projected onto the unit tube; the normal from the tangents
    // dp/du = to_world (2 pi (-y, x, 0)) and dp/dv = to_world (0, 0, 1), turned outward.
    V3f local = transform_point(c.to_object, near_point);
    const float r = std::hypot(local.x, local.y);
    if (r > 0) {
      local.x /= r;
      local.y /= r;
    } else {
      local.x = 1;
    }
    local.z = std::clamp(local.z, 0.0f, 1.0f);
    sp.p = transform_point(c.to_world, local);
    const V3f dp_du = transform_vector(c.to_world, V3f(-local.y, local.x, 0)),
              dp_dv = transform_vector(c.to_world, V3f(0, 0, 1));
    V3f n = normalize(cross(dp_du, dp_dv));
    if (dot(n, transform_vector(c.to_world, V3f(local.x, local.y, 0))) < 0) n = -n;
    sp.ng = flip ? -n : n;
    sp.ns = sp.ng;
    float phi = std::atan2(local.y, local.x);
    if (phi < 0) phi += 2 * kPi;
    sp.uv = V2f(phi / (2 * kPi), local.z);
    sp.dpdu = dp_du * (2 * kPi);
    sp.dpdv = dp_dv;
    return sp;
  }
  const V3f rel = near_point - c.p0;
  const float z = std::clamp(dot(rel, c.axis), 0.0f, c.length);
  V3f radial = rel - c.axis * dot(rel, c.axis);
  const float len = radial.length();
  const V3f n = len > 0 ? radial / len : c.x_axis;
  sp.p = c.p0 + c.axis * z + n * c.radius;  // re-projected onto the surface
  sp.ng = flip ? -n : n;
  sp.ns = sp.ng;
  // Mitsuba's cylinder parameterisation: u = phi / 2 pi, v = height along the axis in [0, 1].
  float phi = std::atan2(dot(n, c.y_axis), dot(n, c.x_axis));
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(phi / (2 * kPi), c.length > 0 ? z / c.length : 0);
  // Mitsuba 3's cylinder.cpp: dp/du = 2 pi r (the tangent around the axis), dp/dv = the axis.
  sp.dpdu = cross(c.axis, n) * (2 * kPi * c.radius);
  sp.dpdv = c.axis * c.length;
  return sp;
}

SurfacePoint sample_cylinder(const Cylinder& c, const V2f& u, bool flip) {
  // Uniform in (phi, z) is uniform in area only on a circular tube (the parser refuses to make
  // any other one emit).
  assert(c.circular);
  const float phi = 2 * kPi * u.y;
  const V3f n = c.x_axis * std::cos(phi) + c.y_axis * std::sin(phi);
  return cylinder_surface(c, c.p0 + c.axis * (u.x * c.length) + n * c.radius, flip);
}

}  // namespace darkroom
