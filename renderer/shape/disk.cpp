// Mitsuba's disk: a flat unit disk in its frame, seen from both sides, front side +z.
#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

bool intersect_disk(const Disk& disk, const V3f& o, const V3f& d, float t_max, float& t) {
  // In double: the plane's distance term cancels for rays leaving the disk at a grazing angle.
  const double dn = double(d.x) * disk.normal.x + double(d.y) * disk.normal.y +
                    double(d.z) * disk.normal.z;
  if (dn == 0) return false;
  const double oc[3] = {double(o.x) - disk.center.x, double(o.y) - disk.center.y,
                        double(o.z) - disk.center.z};
  const double hit_t =
      -(oc[0] * disk.normal.x + oc[1] * disk.normal.y + oc[2] * disk.normal.z) / dn;
  if (!(hit_t > 0 && hit_t < t_max)) return false;
  const double p[3] = {oc[0] + hit_t * d.x, oc[1] + hit_t * d.y, oc[2] + hit_t * d.z};
  if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > double(disk.radius) * disk.radius) return false;
  t = float(hit_t);
  return true;
}

SurfacePoint disk_surface(const Disk& disk, const V3f& near_point, bool flip) {
  SurfacePoint sp;
  V3f local = near_point - disk.center;
  local -= disk.normal * dot(local, disk.normal);  // back onto the plane
  sp.p = disk.center + local;
  sp.ng = flip ? -disk.normal : disk.normal;
  sp.ns = sp.ng;
  // Mitsuba's disk parameterisation: u = r (of the unit disk), v = phi / 2 pi.
  const V3f y_axis = cross(disk.normal, disk.x_axis);
  float phi = std::atan2(dot(local, y_axis), dot(local, disk.x_axis));
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(std::min(local.length() / disk.radius, 1.0f), phi / (2 * kPi));
  return sp;
}

SurfacePoint sample_disk(const Disk& disk, const V2f& u, bool flip) {
  const float r = disk.radius * std::sqrt(u.x), phi = 2 * kPi * u.y;
  const V3f y_axis = cross(disk.normal, disk.x_axis);
  return disk_surface(
      disk, disk.center + (disk.x_axis * std::cos(phi) + y_axis * std::sin(phi)) * r, flip);
}

}  // namespace darkroom
