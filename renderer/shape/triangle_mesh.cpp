#include <cmath>

#include "renderer/scene.h"

namespace darkroom {

SurfacePoint mesh_surface(const TriangleMesh& mesh, std::uint32_t triangle, float u, float v,
                          bool flip) {
  const std::uint32_t* idx = &mesh.indices[3 * std::size_t(triangle)];
  const V3f &p0 = mesh.positions[idx[0]], &p1 = mesh.positions[idx[1]],
            &p2 = mesh.positions[idx[2]];
  float w = 1 - u - v;
  SurfacePoint sp;
  sp.p = mesh_point(mesh, triangle, u, v);
  sp.ng = normalize(cross(p1 - p0, p2 - p0));
  if (flip) sp.ng = -sp.ng;
  sp.ns = sp.ng;
  if (!mesh.normals.empty()) {
    V3f n = mesh.normals[idx[0]] * w + mesh.normals[idx[1]] * u + mesh.normals[idx[2]] * v;
    float len = n.length();
    if (len > 0) {
      n /= len;
      sp.ns = dot(n, sp.ng) < 0 ? -n : n;
    }
  }
  // Mitsuba 3 (mesh.cpp, up to 3.7): dp/du and dp/dv of the triangle's uv map where it has
  // one, else the face normal's orthonormal basis.
  bool tangents = false;
  if (!mesh.uvs.empty()) {
    const V2f &uv0 = mesh.uvs[idx[0]], &uv1 = mesh.uvs[idx[1]], &uv2 = mesh.uvs[idx[2]];
    sp.uv = uv0 * w + uv1 * u + uv2 * v;
    const V2f duv1 = uv1 - uv0, duv2 = uv2 - uv0;
    const float det = duv1.x * duv2.y - duv1.y * duv2.x;
    if (det != 0) {
      const V3f dp1 = p1 - p0, dp2 = p2 - p0;
      const float inv = 1 / det;
      sp.dpdu = (dp1 * duv2.y - dp2 * duv1.y) * inv;
      sp.dpdv = (dp2 * duv1.x - dp1 * duv2.x) * inv;
      tangents = true;
    }
  } else {
    sp.uv = V2f(u, v);
  }
  if (!tangents) {
    const Frame basis(flip ? -sp.ng : sp.ng);
    sp.dpdu = basis.s;
    sp.dpdv = basis.t;
  }
  if (!mesh.attributes.empty())
    sp.mesh_site = MeshAttributeSite{&mesh.attributes, triangle, {idx[0], idx[1], idx[2]}, V2f(u, v)};
  return sp;
}

float triangle_area(const TriangleMesh& mesh, std::uint32_t triangle) {
  const std::uint32_t* idx = &mesh.indices[3 * std::size_t(triangle)];
  const V3f &p0 = mesh.positions[idx[0]], &p1 = mesh.positions[idx[1]],
            &p2 = mesh.positions[idx[2]];
  return 0.5f * cross(p1 - p0, p2 - p0).length();
}

float shape_area(const Shape& shape) {
  if (const auto* sphere = std::get_if<Sphere>(&shape.geometry))
    return 4 * kPi * sphere->radius * sphere->radius;
  if (const auto* disk = std::get_if<Disk>(&shape.geometry)) return disk_area(*disk);
  if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry))
    return 2 * kPi * cylinder->radius * cylinder->length;
  if (std::holds_alternative<SdfGrid>(shape.geometry)) return 0;  // as Mitsuba's: it never emits
  const auto& mesh = std::get<TriangleMesh>(shape.geometry);
  double area = 0;
  for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) area += triangle_area(mesh, t);
  return float(area);
}

}  // namespace darkroom
