// Shading frames as Mitsuba builds them: dp/du and dp/dv of meshes (from their uvs, or the face
// normal's basis), spheres, circular cylinders and disks; the frame's tangent along dp/du for anisotropic models
// only; and on a render, an anisotropic highlight that turns with the surface's uv map.
#include "renderer/bsdf/shading_frame.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/merge/compare.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

void expect_near(const V3f& a, const V3f& b, float tolerance, const char* what) {
  EXPECT_NEAR(a.x, b.x, tolerance) << what;
  EXPECT_NEAR(a.y, b.y, tolerance) << what;
  EXPECT_NEAR(a.z, b.z, tolerance) << what;
}

TriangleMesh right_triangle(bool with_uvs) {
  TriangleMesh mesh;
  mesh.positions = {V3f(0, 0, 0), V3f(2, 0, 0), V3f(0, 3, 0)};
  mesh.indices = {0, 1, 2};
  if (with_uvs) mesh.uvs = {V2f(0, 0), V2f(0, 1), V2f(1, 0)};  // u along y, v along x
  return mesh;
}

TEST(ShadingFrameTest, MeshDerivativesFollowTheUvMap) {
  // u runs from p0 to p2 (3 units of y per unit of u), v from p0 to p1 (2 units of x).
  SurfacePoint sp = mesh_surface(right_triangle(true), 0, 0.2f, 0.3f, false);
  expect_near(sp.dpdu, V3f(0, 3, 0), 1e-6f, "dpdu");
  expect_near(sp.dpdv, V3f(2, 0, 0), 1e-6f, "dpdv");
  // A degenerate uv map, or none: the face normal's orthonormal basis (Mitsuba's fallback).
  TriangleMesh flat = right_triangle(true);
  flat.uvs = {V2f(0.5f, 0.5f), V2f(0.5f, 0.5f), V2f(0.5f, 0.5f)};
  for (const TriangleMesh& mesh : {flat, right_triangle(false)}) {
    sp = mesh_surface(mesh, 0, 0.2f, 0.3f, false);
    const Frame basis(V3f(0, 0, 1));
    expect_near(sp.dpdu, basis.s, 1e-6f, "fallback dpdu");
    expect_near(sp.dpdv, basis.t, 1e-6f, "fallback dpdv");
  }
  // flip_normals turns the normal, not the parameterisation.
  sp = mesh_surface(right_triangle(true), 0, 0.2f, 0.3f, true);
  expect_near(sp.ng, V3f(0, 0, -1), 1e-6f, "flipped normal");
  expect_near(sp.dpdu, V3f(0, 3, 0), 1e-6f, "flipped dpdu");
}

TEST(ShadingFrameTest, AnalyticShapesDerivativesAreThoseOfTheirUvMaps) {
  // Finite differences of the surface point along u and v against dp/du and dp/dv.
  const Sphere sphere{V3f(1, -2, 0.5f), 1.5f};
  auto sphere_at = [&](float u, float v) {
    const float phi = 2 * kPi * u, theta = kPi * v;
    return sphere.center + V3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                               std::cos(theta)) * sphere.radius;
  };
  const float h = 1e-3f;
  for (V2f uv : {V2f(0.1f, 0.3f), V2f(0.6f, 0.7f), V2f(0.9f, 0.45f)}) {
    const SurfacePoint sp = sphere_surface(sphere, sphere_at(uv.x, uv.y), false);
    EXPECT_NEAR(sp.uv.x, uv.x, 1e-5f);
    EXPECT_NEAR(sp.uv.y, uv.y, 1e-5f);
    expect_near(sp.dpdu, (sphere_at(uv.x + h, uv.y) - sphere_at(uv.x - h, uv.y)) / (2 * h), 2e-2f,
                "sphere dpdu");
    expect_near(sp.dpdv, (sphere_at(uv.x, uv.y + h) - sphere_at(uv.x, uv.y - h)) / (2 * h), 2e-2f,
                "sphere dpdv");
  }
  // The circular cylinder: u = phi / 2 pi, v along the axis.
  Cylinder cylinder;
  cylinder.p0 = V3f(0.5f, 0, -1);
  cylinder.axis = normalize(V3f(0, 1, 1));
  cylinder.x_axis = V3f(1, 0, 0);
  cylinder.y_axis = cross(cylinder.axis, cylinder.x_axis);
  cylinder.length = 3;
  cylinder.radius = 0.7f;
  auto tube_at = [&](float u, float v) {
    const float phi = 2 * kPi * u;
    return cylinder.p0 + cylinder.axis * (v * cylinder.length) +
           (cylinder.x_axis * std::cos(phi) + cylinder.y_axis * std::sin(phi)) * cylinder.radius;
  };
  for (V2f uv : {V2f(0.1f, 0.3f), V2f(0.7f, 0.8f)}) {
    const SurfacePoint sp = cylinder_surface(cylinder, tube_at(uv.x, uv.y), false);
    EXPECT_NEAR(sp.uv.x, uv.x, 1e-5f);
    expect_near(sp.dpdu, (tube_at(uv.x + h, uv.y) - tube_at(uv.x - h, uv.y)) / (2 * h), 2e-2f,
                "cylinder dpdu");
    expect_near(sp.dpdv, (tube_at(uv.x, uv.y + h) - tube_at(uv.x, uv.y - h)) / (2 * h), 2e-2f,
                "cylinder dpdv");
  }
  // The disk: u = r along the radius, dp/dv of unit length in the angle (Mitsuba's scale).
  Disk disk;
  disk.center = V3f(0, 0, 1);
  disk.normal = normalize(V3f(0, 1, 1));
  disk.x_axis = V3f(1, 0, 0);
  disk.radius = 2;
  const V3f y_axis = cross(disk.normal, disk.x_axis);
  const float phi = 1.1f, r = 0.6f;
  const SurfacePoint sp =
      disk_surface(disk, disk.center + (disk.x_axis * std::cos(phi) + y_axis * std::sin(phi)) *
                                           (r * disk.radius),
                   false);
  EXPECT_NEAR(sp.uv.x, r, 1e-5f);
  expect_near(sp.dpdu, (disk.x_axis * std::cos(phi) + y_axis * std::sin(phi)) * disk.radius,
              1e-5f, "disk dpdu");
  expect_near(sp.dpdv, (y_axis * std::cos(phi) - disk.x_axis * std::sin(phi)) * disk.radius,
              1e-5f, "disk dpdv");
}

TEST(ShadingFrameTest, TangentOnlyForAnisotropicModels) {
  SurfacePoint sp;
  sp.ns = normalize(V3f(0.2f, -0.1f, 1));
  sp.ng = V3f(0, 0, 1);
  sp.dpdu = V3f(3, 1, 0.5f);
  const Frame f = tangent_frame(sp);
  // Orthonormal, right-handed, n the shading normal, s in the plane of n and dp/du.
  EXPECT_NEAR(dot(f.s, f.s), 1, 1e-6f);
  EXPECT_NEAR(dot(f.t, f.t), 1, 1e-6f);
  EXPECT_NEAR(dot(f.s, f.n), 0, 1e-6f);
  EXPECT_NEAR(dot(f.s, f.t), 0, 1e-6f);
  expect_near(cross(f.s, f.t), f.n, 1e-6f, "handedness");
  expect_near(f.n, sp.ns, 0, "normal");
  EXPECT_NEAR(dot(cross(sp.ns, sp.dpdu), f.s), 0, 1e-6f);
  EXPECT_GT(dot(f.s, sp.dpdu), 0);
  // No usable tangent: dp/du zero or along the normal.
  for (V3f dpdu : {V3f(0, 0, 0), sp.ns * 2.0f}) {
    sp.dpdu = dpdu;
    const Frame g = tangent_frame(sp);
    const Frame basis(sp.ns);
    expect_near(g.s, basis.s, 0, "fallback");
  }
  sp.dpdu = V3f(3, 1, 0.5f);
  // An isotropic model keeps the normal's own basis (bit for bit the frame it had before).
  Bsdf rough{RoughConductorBsdf{}, false, std::nullopt};
  expect_near(shading_frame(rough, sp, V3f(0, 0, 1)).frame.s, Frame(sp.ns).s, 0, "isotropic");
  std::get<RoughConductorBsdf>(rough.model).roughness.anisotropic = true;
  expect_near(shading_frame(rough, sp, V3f(0, 0, 1)).frame.s, f.s, 0, "anisotropic");
}

// A rectangle under a point light, seen from above, with an anisotropic rough conductor: turned
// a quarter turn about its normal (so dp/du turns with it) and given swapped alphas it is the
// same surface and renders the same picture; with the alphas unswapped it does not.
class AnisotropicRenderTest : public TempDirTest {
 protected:
  MergePart render(float angle, float alpha_u, float alpha_v, std::uint32_t seed) {
    const std::string body = fmt::format(R"(
  <shape type="rectangle">
    <transform name="to_world"><rotate z="1" angle="{}"/><scale value="2"/></transform>
    <bsdf type="roughconductor"><string name="distribution" value="ggx"/>
      <float name="alpha_u" value="{}"/><float name="alpha_v" value="{}"/></bsdf>
  </shape>
  <emitter type="point"><point name="position" x="0.7" y="0.3" z="2"/>
    <rgb name="intensity" value="10"/></emitter>)",
                                         angle, alpha_u, alpha_v);
    const std::string file = path(fmt::format("s{}.xml", count_++));
    write_text(file, scene_xml(16, 16, "-0.4, 0.2, 3", "0, 0, 0", "0, 1, 0", 60, body, 2, true));
    RenderSettings settings;
    settings.spp = 256;
    settings.seed = seed;
    settings.sampler = SamplerKind::Independent;
    MergePart part;
    part.image = render_scene(load_scene(file), settings).image;
    part.header = read_part_header(file, part.image);
    return part;
  }
  int count_ = 0;
};

TEST_F(AnisotropicRenderTest, HighlightTurnsWithTheUvMap) {
  const MergePart reference = render(0, 0.05f, 0.4f, 1);
  const CompareResult same = compare_to_reference(render(90, 0.4f, 0.05f, 2), reference, {});
  const CompareResult other = compare_to_reference(render(90, 0.05f, 0.4f, 2), reference, {});
  EXPECT_TRUE(same.passed) << same.passing_fraction();
  EXPECT_FALSE(other.passed) << other.passing_fraction();
  EXPECT_LT(other.passing_fraction(), 0.9);
}

}  // namespace
}  // namespace darkroom::testing
