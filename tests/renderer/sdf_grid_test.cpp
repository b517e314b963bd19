// Mitsuba 3's sdfgrid: a sphere's distance sampled on a grid is hit where its trilinear function
// is zero, close to the sphere; the voxel-list path (Embree, one primitive per voxel) finds
// what marching every voxel finds; gradients match finite differences; smooth normals follow
// the sphere's across voxel faces where analytic ones jump; a white furnace; the file's errors
// and an emitting grid end in one line. Also the uv of Mitsuba 3's cube faces and of a rotated
// sphere, which various_shapes textures.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "renderer/embree_scene.h"
#include "renderer/rng.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr int kN = 24;  // samples per axis
const V3d kCentre(0.5, 0.5, 0.5);
constexpr double kRadius = 0.3;

std::vector<float> sphere_values(int n) {
  std::vector<float> v;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        v.push_back(float((V3d(i, j, k) / double(n - 1) - kCentre).length() - kRadius));
  return v;
}

void write_vol(const std::string& path, int nx, int ny, int nz, const std::vector<float>& values,
               int encoding = 1, int channels = 1) {
  std::ofstream out(path, std::ios::binary);
  out.write("VOL\x03", 4);
  const std::int32_t header[5] = {encoding, nx, ny, nz, channels};
  out.write(reinterpret_cast<const char*>(header), sizeof(header));
  const float box[6] = {0, 0, 0, 1, 1, 1};
  out.write(reinterpret_cast<const char*>(box), sizeof(box));
  out.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * 4));
}

SdfGrid sphere_grid(const M44f& to_world = M44f(), bool smooth = true) {
  SdfGrid sdf;
  sdf.grid = std::make_shared<const SdfGridData>(*make_sdf_grid_data(kN, kN, kN, sphere_values(kN)));
  sdf.to_world = to_world;
  sdf.to_object = to_world.inverse();
  sdf.smooth_normals = smooth;
  return sdf;
}

// The first hit over the voxel list, primitive by primitive (what Embree's traversal returns).
bool hit_by_voxel_list(const SdfGrid& sdf, const V3f& o, const V3f& d, float& t) {
  bool found = false;
  float best = kInfinity;
  for (std::uint32_t p = 0; p < sdf.grid->voxels.size(); ++p) {
    float tp = 0;
    if (intersect_sdf_voxel(sdf, p, o, d, best, tp)) {
      best = tp;
      found = true;
    }
  }
  t = best;
  return found;
}

TEST(SdfGridTest, HitsLieOnTheZeroSetNearTheSphereAndBothPathsAgree) {
  M44f to_world;
  to_world.setScale(V3f(2, 3, 1.5f));
  const SdfGrid sdf = sphere_grid(to_world);
  // Voxels crossed: a shell, far fewer than all 23^3.
  EXPECT_GT(sdf.grid->voxels.size(), 500u);
  EXPECT_LT(sdf.grid->voxels.size(), 23u * 23 * 23 / 4);
  Rng rng(3, 0, 0);
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const V3f target = transform_point(
        to_world, V3f(0.3f + 0.4f * rng.next_float(), 0.3f + 0.4f * rng.next_float(),
                      0.3f + 0.4f * rng.next_float()));
    const V3f o = V3f(6 * rng.next_float() - 3, 6 * rng.next_float() - 3, 6);
    const V3f d = normalize(target - o);
    float t_list = 0, t_ref = 0;
    const bool a = hit_by_voxel_list(sdf, o, d, t_list);
    const bool b = intersect_sdf_grid_reference(sdf, o, d, kInfinity, t_ref);
    ASSERT_EQ(a, b) << i;
    if (!a) continue;
    ++hits;
    EXPECT_NEAR(t_list, t_ref, 1e-6f * t_ref) << i;
    V3f local = transform_point(sdf.to_object, o + d * t_list);
    const V3d p(local.x, local.y, local.z);
    EXPECT_LT(std::fabs(sdf_value(*sdf.grid, p)), 2e-6) << i;
    // Trilinear interpolation of a sphere's distance stays within a voxel's curvature error.
    EXPECT_NEAR((p - kCentre).length(), kRadius, 2e-3) << i;
  }
  EXPECT_GT(hits, 200);
  // t_max honoured; a ray starting inside the sphere hits it from inside.
  float t = 0;
  const V3f centre = transform_point(to_world, V3f(0.5f));
  EXPECT_FALSE(intersect_sdf_grid_reference(sdf, centre + V3f(0, 0, 5), V3f(0, 0, -1), 1.0f, t));
  ASSERT_TRUE(hit_by_voxel_list(sdf, centre, V3f(0, 0, 1), t));
  EXPECT_NEAR(t, 0.3 * 1.5, 3e-3);
}

TEST(SdfGridTest, GradientIsTheTrilinearPiecesDerivative) {
  const SdfGrid sdf = sphere_grid();
  Rng rng(4, 0, 0);
  for (int i = 0; i < 200; ++i) {
    // A point inside one voxel (away from its faces), and finite differences within it.
    const V3d cell(std::floor(rng.next_float() * (kN - 1)), std::floor(rng.next_float() * (kN - 1)),
                   std::floor(rng.next_float() * (kN - 1)));
    const V3d f(0.2 + 0.6 * rng.next_float(), 0.2 + 0.6 * rng.next_float(), 0.2 + 0.6 * rng.next_float());
    const V3d p = (cell + f) / double(kN - 1);
    const V3d g = sdf_gradient(*sdf.grid, p);
    const double h = 1e-6;
    for (int a = 0; a < 3; ++a) {
      V3d lo = p, hi = p;
      lo[a] -= h;
      hi[a] += h;
      const double fd = (sdf_value(*sdf.grid, hi) - sdf_value(*sdf.grid, lo)) / (2 * h);
      EXPECT_NEAR(g[a], fd, 1e-5 * std::max(1.0, std::fabs(fd))) << i << " axis " << a;
    }
  }
}

TEST(SdfGridTest, SmoothNormalsFollowTheSphereAndStayContinuousAcrossVoxelFaces) {
  const SdfGrid sdf = sphere_grid();
  double smooth_jump = 0, analytic_jump = 0, worst_angle = 0;
  Rng rng(5, 0, 0);
  for (int i = 0; i < 200; ++i) {
    // A point of the sphere on a voxel face x = const, and points just either side of it.
    const double theta = std::acos(2 * rng.next_float() - 1), phi = 2 * kPi * rng.next_float();
    V3d q = kCentre + V3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                          std::cos(theta)) * kRadius;
    q.x = std::round(q.x * (kN - 1)) / (kN - 1);
    const V3d left = q - V3d(1e-7, 0, 0), right = q + V3d(1e-7, 0, 0);
    const V3d sl = sdf_smooth_normal(*sdf.grid, left).normalized();
    const V3d sr = sdf_smooth_normal(*sdf.grid, right).normalized();
    const V3d al = sdf_gradient(*sdf.grid, left).normalized();
    const V3d ar = sdf_gradient(*sdf.grid, right).normalized();
    smooth_jump = std::max(smooth_jump, (sl - sr).length());
    analytic_jump = std::max(analytic_jump, (al - ar).length());
    const V3d truth = (q - kCentre).normalized();
    worst_angle = std::max(worst_angle, std::acos(std::clamp(sl.dot(truth), -1.0, 1.0)));
  }
  fmt::print("normal jump across voxel faces: smooth {:.2e}, analytic {:.2e}; worst angle to the "
             "sphere's {:.3f} degrees\n", smooth_jump, analytic_jump, worst_angle * 180 / kPi);
  EXPECT_LT(smooth_jump, 1e-4);
  EXPECT_GT(analytic_jump, 100 * smooth_jump);
  EXPECT_LT(worst_angle * 180 / kPi, 3.0);
}

class SdfGridSceneTest : public Mitsuba3BodyTest {};

TEST_F(SdfGridSceneTest, EmbreeFindsWhatTheReferenceFindsAndTheNormalsFaceOut) {
  write_vol(path("sphere.vol"), kN, kN, kN, sphere_values(kN));
  const Scene scene = scene_of(R"(<shape type="sdfgrid"><string name="filename" value="sphere.vol"/>
    <transform name="to_world"><scale value="4"/><translate value="-2, -2, -2"/></transform></shape>)");
  ASSERT_EQ(scene.shapes.size(), 1u);
  const auto& sdf = std::get<SdfGrid>(scene.shapes[0].geometry);
  EmbreeScene embree(scene);
  Rng rng(6, 0, 0);
  for (int i = 0; i < 200; ++i) {
    const V3f o(10 * rng.next_float() - 5, 10 * rng.next_float() - 5, 10 * rng.next_float() - 5);
    const V3f target(2 * rng.next_float() - 1, 2 * rng.next_float() - 1, 2 * rng.next_float() - 1);
    const V3f d = normalize(target - o);
    RayHit hit;
    float t_ref = 0;
    const bool found = embree.intersect(o, d, kInfinity, hit);
    ASSERT_EQ(found, intersect_sdf_grid_reference(sdf, o, d, kInfinity, t_ref)) << i;
    EXPECT_EQ(embree.occluded(o, d, kInfinity), found) << i;
    if (!found) continue;
    EXPECT_NEAR(hit.t, t_ref, 1e-5 * t_ref) << i;
    const SurfacePoint sp = embree.surface(hit, o, d);
    // Radius 1.2 at the origin; normals outward, ns close to ng.
    EXPECT_NEAR(sp.p.length(), 1.2, 0.01) << i;
    EXPECT_GT(dot(sp.ng, normalize(sp.p)), 0.99) << i;
    EXPECT_GT(dot(sp.ns, normalize(sp.p)), 0.99) << i;
    EXPECT_EQ(sp.uv, V2f(0, 0));
  }
}

TEST_F(SdfGridSceneTest, WhiteFurnace) {
  // A convex diffuse object of albedo 0.5 under a uniform background of 1 shows 0.5 wherever
  // it is seen (no interreflection), whatever its normals: here the analytic ones, the
  // geometric normal the shading uses.
  write_vol(path("sphere.vol"), kN, kN, kN, sphere_values(kN));
  write_text(path("f.xml"), R"(<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="8"/></integrator>
  <sensor type="perspective"><float name="fov" value="4"/>
    <transform name="to_world"><lookat origin="0, 0, 30" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>
      <rfilter type="box"/></film></sensor>
  <emitter type="constant"/>
  <shape type="sdfgrid"><string name="filename" value="sphere.vol"/>
    <string name="normals" value="analytic"/>
    <transform name="to_world"><scale value="4"/><translate value="-2, -2, -2"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
</scene>)");
  RenderSettings settings;
  settings.spp = 256;
  settings.crop = Window{2, 2, 4, 4};  // the middle, all on the sphere
  const ChannelStats s = channel_stats(render_scene(load_scene(path("f.xml")), settings).image, 1);
  fmt::print("sdfgrid furnace: {:.5f} +- {:.5f} (exact 0.5)\n", s.mean, s.standard_error);
  EXPECT_NEAR(s.mean, 0.5, 4 * s.standard_error + 1e-4);
}

TEST_F(SdfGridSceneTest, BadFilesAndAnEmittingGridEndInOneLine) {
  write_vol(path("two.vol"), 2, 2, 2, std::vector<float>(8, 1.0f));
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="two.vol"/></shape>)")
                .find("no voxel holds the surface"), std::string::npos);
  write_vol(path("rgb.vol"), 2, 2, 2, std::vector<float>(24, 1.0f), 1, 3);
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="rgb.vol"/></shape>)")
                .find("with 3 channels"), std::string::npos);
  std::vector<float> short_values(7, -1.0f);
  write_vol(path("short.vol"), 2, 2, 2, short_values);
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="short.vol"/></shape>)")
                .find("ends before its 2 x 2 x 2 values"), std::string::npos);
  write_text(path("text.vol"), "not a volume");
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="text.vol"/></shape>)")
                .find("is not a grid volume file"), std::string::npos);
  write_vol(path("ok.vol"), kN, kN, kN, sphere_values(kN));
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="ok.vol"/>
    <string name="normals" value="flat"/></shape>)").find("normals 'flat'"), std::string::npos);
  EXPECT_NE(error_of(R"(<shape type="sdfgrid"><string name="filename" value="ok.vol"/>
    <emitter type="area"/></shape>)").find("an sdfgrid cannot emit"), std::string::npos);
}

TEST_F(SdfGridSceneTest, CubeFacesAndRotatedSpheresHaveMitsubasUv) {
  // Mitsuba 3's cube: on +z, corner (1, -1) has uv (0, 1) and (-1, 1) has (1, 0)... sampled at
  // points a quarter in from two corners.
  const Scene cube = scene_of(R"(<shape type="cube"/>)");
  EmbreeScene traced(cube);
  auto uv_at = [&](const EmbreeScene& e, const V3f& o, const V3f& d) {
    RayHit hit;
    EXPECT_TRUE(e.intersect(o, d, kInfinity, hit));
    return e.surface(hit, o, d).uv;
  };
  // +z face: (x, y) = (1, -1) -> (0, 1), (1, 1) -> (1, 1), (-1, 1) -> (1, 0): u = (y + 1) / 2,
  // v = (x + 1) / 2.
  V2f uv = uv_at(traced, V3f(0.5f, -0.5f, 5), V3f(0, 0, -1));
  EXPECT_NEAR(uv.x, 0.25f, 1e-5);
  EXPECT_NEAR(uv.y, 0.75f, 1e-5);
  // -y face: (x, z) = (1, -1) -> (0, 1), (1, 1) -> (1, 1), (-1, 1) -> (1, 0).
  uv = uv_at(traced, V3f(0.5f, -5, 0.5f), V3f(0, 1, 0));
  EXPECT_NEAR(uv.x, 0.75f, 1e-5);
  EXPECT_NEAR(uv.y, 0.75f, 1e-5);
  // A sphere turned 90 degrees about x: its pole (uv v = 0) is at world -y... the frame's +z
  // goes to world -y, so the point (0, -1, 0) has theta 0.
  const Scene sphere = scene_of(R"(<shape type="sphere"><transform name="to_world">
    <rotate x="1" angle="90"/></transform></shape>)");
  EmbreeScene ball(sphere);
  uv = uv_at(ball, V3f(0, -5, 0), V3f(0, 1, 0));
  EXPECT_NEAR(uv.y, 0, 1e-3);
  uv = uv_at(ball, V3f(0, 5, 0), V3f(0, -1, 0));
  EXPECT_NEAR(uv.y, 1, 1e-3);
}

}  // namespace
}  // namespace darkroom::testing
