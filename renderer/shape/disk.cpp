// Mitsuba's disk: a flat unit disk in its frame, seen from both sides, front side +z. Under a
// similarity it is a circle, tested by its radius; under any other affine to_world an ellipse,
// tested in the unit disk's space as Mitsuba 3 does (src/shapes/disk.cpp).
#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

std::optional<Disk> make_disk(const M44f& to_world) {
  const V3f x = transform_vector(to_world, V3f(1, 0, 0)), y = transform_vector(to_world, V3f(0, 1, 0)),
            z = transform_vector(to_world, V3f(0, 0, 1));
  const V3f plane_normal = cross(x, y);
  if (!(plane_normal.length() > 0) || !(std::fabs(to_world.determinant()) > 0)) return std::nullopt;
  Disk disk;
  disk.center = transform_point(to_world, V3f(0, 0, 0));
  disk.x_axis = normalize(x);
  disk.radius = x.length();
  // A similarity: x, y, z of one length and orthogonal (1e-4 relative).
  const float scale = disk.radius, tolerance = 1e-4f * scale;
  disk.circular = std::fabs(y.length() - scale) <= tolerance &&
                  std::fabs(z.length() - scale) <= tolerance &&
                  std::fabs(dot(x, y)) <= tolerance * scale &&
                  std::fabs(dot(y, z)) <= tolerance * scale &&
                  std::fabs(dot(x, z)) <= tolerance * scale;
  // Circular: to_world's +z; otherwise the inverse transpose's image of +z, which is x cross y
  // on the side of z (the sign of the determinant).
  disk.normal = disk.circular ? normalize(z)
                              : normalize(dot(plane_normal, z) < 0 ? -plane_normal : plane_normal);
  disk.to_world = to_world;
  disk.to_object = to_world.inverse();
  return disk;
}

float disk_area(const Disk& disk) {
  if (disk.circular) return kPi * disk.radius * disk.radius;
  // An ellipse: pi |x cross y| for the images x, y of the unit disk's axes.
  return kPi * cross(transform_vector(disk.to_world, V3f(1, 0, 0)),
                     transform_vector(disk.to_world, V3f(0, 1, 0)))
                   .length();
}

void disk_bounds(const Disk& disk, V3f& lo, V3f& hi) {
  for (int k = 0; k < 3; ++k) {
    // Along world axis k an ellipse of half-axes x, y reaches sqrt(x_k^2 + y_k^2) (Mitsuba's).
    const float extent =
        disk.circular ? disk.radius : std::hypot(disk.to_world[0][k], disk.to_world[1][k]);
    lo[k] = disk.center[k] - extent;
    hi[k] = disk.center[k] + extent;
  }
}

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
  if (disk.circular) {
    if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] > double(disk.radius) * disk.radius) return false;
  } else {
    // The unit disk's x and y of the offset from the centre (row vectors: p M^-1).
    const M44f& m = disk.to_object;
    const double lx = p[0] * m[0][0] + p[1] * m[1][0] + p[2] * m[2][0];
    const double ly = p[0] * m[0][1] + p[1] * m[1][1] + p[2] * m[2][1];
    if (lx * lx + ly * ly > 1) return false;
  }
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
  float r = 0, phi = 0;
  if (disk.circular) {
    const V3f y_axis = cross(disk.normal, disk.x_axis);
    phi = std::atan2(dot(local, y_axis), dot(local, disk.x_axis));
    r = local.length() / disk.radius;
  } else {
    const V3f unit = transform_vector(disk.to_object, local);
    phi = std::atan2(unit.y, unit.x);
    r = std::hypot(unit.x, unit.y);
  }
  if (phi < 0) phi += 2 * kPi;
  sp.uv = V2f(std::min(r, 1.0f), phi / (2 * kPi));
  // Mitsuba 3's disk.cpp: dp/du = to_world (cos phi, sin phi, 0), dp/dv = to_world (-sin phi,
  // cos phi, 0) (dp/dv without the 2 pi of v's range, as Mitsuba has it).
  const float c = std::cos(phi), s = std::sin(phi);
  if (disk.circular) {
    const V3f y_axis = cross(disk.normal, disk.x_axis);
    sp.dpdu = (disk.x_axis * c + y_axis * s) * disk.radius;
    sp.dpdv = (y_axis * c - disk.x_axis * s) * disk.radius;
  } else {
    sp.dpdu = transform_vector(disk.to_world, V3f(c, s, 0));
    sp.dpdv = transform_vector(disk.to_world, V3f(-s, c, 0));
  }
  return sp;
}

SurfacePoint sample_disk(const Disk& disk, const V2f& u, bool flip) {
  // Uniform on the unit disk, hence in area on its affine image too.
  const float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
  if (!disk.circular)
    return disk_surface(
        disk, transform_point(disk.to_world, V3f(r * std::cos(phi), r * std::sin(phi), 0)), flip);
  const V3f y_axis = cross(disk.normal, disk.x_axis);
  return disk_surface(disk,
                      disk.center + (disk.x_axis * std::cos(phi) + y_axis * std::sin(phi)) *
                                        (disk.radius * r),
                      flip);
}

}  // namespace darkroom
