#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

SurfacePoint sphere_surface(const Sphere& sphere, const V3f& near_point, bool flip) {
  SurfacePoint sp;
  V3f d = near_point - sphere.center;
  float len = d.length();
  V3f n = len > 0 ? d / len : V3f(0, 0, 1);
  // Re-project onto the surface: the float hit point may lie a little inside or outside.
  sp.p = sphere.center + n * sphere.radius;
  sp.ng = flip ? -n : n;
  sp.ns = sp.ng;
  // Mitsuba's sphere parameterisation in its frame: u = phi / 2 pi, v = theta / pi.
  const V3f l(dot(n, sphere.axis_x), dot(n, sphere.axis_y), dot(n, sphere.axis_z));
  float phi = std::atan2(l.y, l.x);
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(phi / (2 * kPi), std::acos(std::clamp(l.z, -1.0f, 1.0f)) / kPi);
  // Mitsuba 3's sphere.cpp: dp/du = 2 pi r (-y, x, 0), dp/dv = pi r (z cos phi, z sin phi, -rd),
  // rd = sqrt(x^2 + y^2), in the frame; at the poles dp/dv = pi r (1, 0, 0).
  const float rd = std::sqrt(l.x * l.x + l.y * l.y);
  auto to_world = [&](const V3f& v) {
    return sphere.axis_x * v.x + sphere.axis_y * v.y + sphere.axis_z * v.z;
  };
  sp.dpdu = to_world(V3f(-l.y, l.x, 0)) * (2 * kPi * sphere.radius);
  sp.dpdv = to_world(rd > 0 ? V3f(l.z * l.x / rd, l.z * l.y / rd, -rd) : V3f(1, 0, 0)) *
            (kPi * sphere.radius);
  return sp;
}

}  // namespace darkroom
