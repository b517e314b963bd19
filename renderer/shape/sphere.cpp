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
  // Mitsuba's sphere parameterisation: u = phi / 2 pi, v = theta / pi.
  float phi = std::atan2(n.y, n.x);
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(phi / (2 * kPi), std::acos(std::clamp(n.z, -1.0f, 1.0f)) / kPi);
  // Mitsuba 3's sphere.cpp: dp/du = 2 pi r (-y, x, 0), dp/dv = pi r (z cos phi, z sin phi, -rd),
  // rd = sqrt(x^2 + y^2); at the poles dp/dv = pi r (1, 0, 0).
  const float rd = std::sqrt(n.x * n.x + n.y * n.y);
  sp.dpdu = V3f(-n.y, n.x, 0) * (2 * kPi * sphere.radius);
  sp.dpdv = (rd > 0 ? V3f(n.z * n.x / rd, n.z * n.y / rd, -rd) : V3f(1, 0, 0)) *
            (kPi * sphere.radius);
  return sp;
}

}  // namespace darkroom
