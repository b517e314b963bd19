// Mitsuba's analytic disk and cylinder (areas, hit points, elliptic disks, emission sampled
// with the right density), .serialized meshes (and hostile ones), shapegroup + instance,
// face_normals and flip_tex_coords.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <set>

#include "renderer/embree_scene.h"
#include "renderer/rng.h"
#include "renderer/shape/mesh_io.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// A .serialized mesh as Mitsuba writes one: header, then a zlib stream.
struct SerializedMesh {
  std::vector<float> positions, normals, uvs;
  std::vector<std::uint32_t> indices;
  std::uint32_t extra_flags = 0;
};

template <typename T>
void put(std::string& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out += char((std::uint64_t(v) >> (8 * i)) & 0xff);
}

void put_real(std::string& out, float v, bool doubles) {
  if (doubles) {
    double d = v;
    std::uint64_t bits;
    std::memcpy(&bits, &d, 8);
    put(out, bits);
  } else {
    std::uint32_t bits;
    std::memcpy(&bits, &v, 4);
    put(out, bits);
  }
}

std::string serialized_file(const std::vector<SerializedMesh>& meshes, int version, bool doubles) {
  std::string file;
  std::vector<std::uint64_t> offsets;
  for (const SerializedMesh& m : meshes) {
    offsets.push_back(file.size());
    put<std::uint16_t>(file, 0x041C);
    put<std::uint16_t>(file, std::uint16_t(version));
    std::string raw;
    std::uint32_t flags = (doubles ? 0x2000 : 0x1000) | m.extra_flags;
    if (!m.normals.empty()) flags |= 0x1;
    if (!m.uvs.empty()) flags |= 0x2;
    put(raw, flags);
    if (version == 4) raw += std::string("mesh") + '\0';
    put<std::uint64_t>(raw, m.positions.size() / 3);
    put<std::uint64_t>(raw, m.indices.size() / 3);
    for (float v : m.positions) put_real(raw, v, doubles);
    for (float v : m.normals) put_real(raw, v, doubles);
    for (float v : m.uvs) put_real(raw, v, doubles);
    for (std::uint32_t i : m.indices) put(raw, i);
    uLongf size = compressBound(uLong(raw.size()));
    std::string packed(size, '\0');
    compress(reinterpret_cast<Bytef*>(packed.data()), &size,
             reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()));
    file += packed.substr(0, size);
  }
  for (std::uint64_t o : offsets) {
    if (version == 4) put(file, o);
    else put(file, std::uint32_t(o));
  }
  put(file, std::uint32_t(meshes.size()));
  return file;
}

SerializedMesh triangle_at(float x) {
  SerializedMesh m;
  m.positions = {x, 0, 0, x + 1, 0, 0, x, 1, 0};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.uvs = {0, 0, 1, 0, 0, 1};
  m.indices = {0, 1, 2};
  return m;
}

class ShapesTest : public Mitsuba3BodyTest {
 protected:
  // Irradiance-derived radiance at the origin of a diffuse plane z = 0 (albedo 0.6) under
  // `light`, by one light strategy: the centre pixel of a camera looking at it from far.
  ChannelStats plane_pixel(const std::string& light, LightStrategy strategy, int spp) {
    write_text(path("p.xml"), scene_xml(3, 3, "40,0,30", "0,0,0", "0,0,1", 0.01f, R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="100"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>)" + light, 2));
    RenderSettings settings;
    settings.spp = spp;
    settings.strategy = strategy;
    settings.crop = Window{1, 1, 1, 1};
    return channel_stats(render_scene(load_scene(path("p.xml")), settings).image, 0);
  }
};

TEST_F(ShapesTest, DiskAreaAndHits) {
  Scene scene = scene_of(R"(<shape type="disk"><transform name="to_world"><scale value="2"/>
    <translate value="0, 0, 1"/></transform></shape>)");
  ASSERT_EQ(scene.shapes.size(), 1u);
  EXPECT_NEAR(shape_area(scene.shapes[0]), 4 * kPiD, 1e-5);
  EmbreeScene embree(scene);
  RayHit hit;
  ASSERT_TRUE(embree.intersect(V3f(1.5f, 0.5f, 5), V3f(0, 0, -1), kInfinity, hit));
  EXPECT_NEAR(hit.t, 4, 1e-5);
  SurfacePoint sp = embree.surface(hit, V3f(1.5f, 0.5f, 5), V3f(0, 0, -1));
  EXPECT_NEAR((sp.p - V3f(1.5f, 0.5f, 1)).length(), 0, 1e-5);
  EXPECT_EQ(sp.ng, V3f(0, 0, 1));
  EXPECT_NEAR(sp.uv.x, std::sqrt(1.5 * 1.5 + 0.25) / 2, 1e-5);  // Mitsuba's u = r
  // Seen from below too (the back side); outside the radius, nothing.
  ASSERT_TRUE(embree.intersect(V3f(0, 0, -1), V3f(0, 0, 1), kInfinity, hit));
  EXPECT_NEAR(hit.t, 2, 1e-5);
  EXPECT_FALSE(embree.intersect(V3f(2.1f, 0, 5), V3f(0, 0, -1), kInfinity, hit));
  EXPECT_FALSE(embree.intersect(V3f(0, 0, 5), V3f(0, 0, -1), 3.9f, hit));  // t_max honoured
  EXPECT_TRUE(embree.occluded(V3f(0, 0, 5), V3f(0, 0, -1), 4.1f));
  EXPECT_FALSE(embree.occluded(V3f(0, 0, 5), V3f(0, 0, -1), 3.9f));
  // Under a non-uniform scale, an ellipse of half-axes 1 and 2 (Mitsuba allows any affine map).
  Scene ellipse = scene_of(R"(<shape type="disk"><transform name="to_world">
    <scale value="1, 2, 1"/></transform></shape>)");
  EXPECT_NEAR(shape_area(ellipse.shapes[0]), 2 * kPiD, 1e-5);
  EmbreeScene traced(ellipse);
  EXPECT_TRUE(traced.intersect(V3f(0, 1.9f, 1), V3f(0, 0, -1), kInfinity, hit));
  EXPECT_TRUE(traced.intersect(V3f(0.6f, 1.5f, 1), V3f(0, 0, -1), kInfinity, hit));  // 0.36+0.56
  EXPECT_FALSE(traced.intersect(V3f(0.7f, 1.5f, 1), V3f(0, 0, -1), kInfinity, hit));  // 0.49+0.56
  EXPECT_FALSE(traced.intersect(V3f(1.1f, 0, 1), V3f(0, 0, -1), kInfinity, hit));
  ASSERT_TRUE(traced.intersect(V3f(0, 1, 1), V3f(0, 0, -1), kInfinity, hit));
  sp = traced.surface(hit, V3f(0, 1, 1), V3f(0, 0, -1));
  EXPECT_NEAR(sp.uv.x, 0.5, 1e-5);   // r of the unit disk
  EXPECT_NEAR(sp.uv.y, 0.25, 1e-5);  // phi / 2 pi of the unit disk's (0, 0.5)
}

TEST_F(ShapesTest, CylinderAreaAndHitsFromOutsideAndInside) {
  Scene scene = scene_of(R"(<shape type="cylinder"><point name="p0" value="0, 0, -1"/>
    <point name="p1" value="0, 0, 2"/><float name="radius" value="0.5"/>
    <transform name="to_world"><scale value="2"/></transform></shape>)");
  ASSERT_EQ(scene.shapes.size(), 1u);
  EXPECT_NEAR(shape_area(scene.shapes[0]), 2 * kPiD * 1 * 6, 1e-4);
  EmbreeScene embree(scene);
  RayHit hit;
  ASSERT_TRUE(embree.intersect(V3f(5, 0, 0), V3f(-1, 0, 0), kInfinity, hit));
  EXPECT_NEAR(hit.t, 4, 1e-5);
  SurfacePoint sp = embree.surface(hit, V3f(5, 0, 0), V3f(-1, 0, 0));
  EXPECT_NEAR((sp.ng - V3f(1, 0, 0)).length(), 0, 1e-6);  // outward
  EXPECT_NEAR(sp.uv.y, 2.0 / 6, 1e-5);                     // z = 0 of [-2, 4]
  // From the axis: the far wall, seen from inside (the normal still points outward).
  ASSERT_TRUE(embree.intersect(V3f(0, 0, 0), V3f(0, 1, 0), kInfinity, hit));
  EXPECT_NEAR(hit.t, 1, 1e-5);
  // Open ends: a ray down the axis and one past the end miss.
  EXPECT_FALSE(embree.intersect(V3f(0, 0, 10), V3f(0, 0, -1), kInfinity, hit));
  EXPECT_FALSE(embree.intersect(V3f(5, 0, 4.5f), V3f(-1, 0, 0), kInfinity, hit));
}

TEST_F(ShapesTest, DiskAndCylinderLightsAreSampledWithTheirAreaDensity) {
  // A disk of radius R and radiance Le facing down at height h over the plane's origin:
  // E = pi Le R^2 / (h^2 + R^2), so L = rho/pi E.
  const double radius = 1, height = 1.5, le = 3;
  const double exact = 0.6 / kPiD * kPiD * le * radius * radius / (height * height + radius * radius);
  const std::string disk = R"(<shape type="disk"><transform name="toWorld">
      <rotate x="1" angle="180"/><translate z="1.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>)";
  for (LightStrategy strategy : {LightStrategy::LightOnly, LightStrategy::BsdfOnly, LightStrategy::Mis}) {
    const ChannelStats s = plane_pixel(disk, strategy, 8192);
    EXPECT_NEAR(s.mean, exact, 4 * s.standard_error + 2e-4 * exact) << int(strategy);
  }
  // A cylinder light lying over the plane: light sampling must agree with BSDF sampling (which
  // never uses the light's area or density).
  const std::string cylinder = R"(<shape type="cylinder"><point name="p0" x="-1" y="0.5" z="1"/>
    <point name="p1" x="1" y="0.5" z="1"/><float name="radius" value="0.3"/>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>)";
  const ChannelStats light = plane_pixel(cylinder, LightStrategy::LightOnly, 16384);
  const ChannelStats bsdf = plane_pixel(cylinder, LightStrategy::BsdfOnly, 16384);
  ASSERT_GT(light.mean, 0.01);
  EXPECT_NEAR(light.mean, bsdf.mean, 4 * std::hypot(light.standard_error, bsdf.standard_error));
  // So must they for a sheared, elliptic disk light (uniform on the unit disk is uniform in
  // area on its affine image).
  const std::string ellipse = R"(<shape type="disk"><transform name="toWorld">
      <scale value="0.5, 1.5, 1"/><matrix value="1 0.7 0 0  0 1 0 0  0 0 1 0  0 0 0 1"/>
      <rotate x="1" angle="160"/><translate x="0.3" z="1.2"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="2"/></emitter></shape>)";
  const ChannelStats ellipse_light = plane_pixel(ellipse, LightStrategy::LightOnly, 16384);
  const ChannelStats ellipse_bsdf = plane_pixel(ellipse, LightStrategy::BsdfOnly, 16384);
  ASSERT_GT(ellipse_light.mean, 0.01);
  EXPECT_NEAR(ellipse_light.mean, ellipse_bsdf.mean,
              4 * std::hypot(ellipse_light.standard_error, ellipse_bsdf.standard_error));
}

TEST_F(ShapesTest, SerializedMeshesByIndexVersionAndPrecision) {
  for (int version : {3, 4})
    for (bool doubles : {false, true}) {
      SerializedMesh face = triangle_at(5);
      face.extra_flags = 0x10;  // the file asks for face normals
      write_text(path("m.serialized"),
                 serialized_file({triangle_at(0), triangle_at(2), face}, version, doubles));
      Scene scene = scene_of(R"(
  <shape type="serialized"><string name="filename" value="m.serialized"/></shape>
  <shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="1"/>
    <transform name="to_world"><translate value="0, 0, 3"/></transform></shape>
  <shape type="serialized"><string name="filename" value="m.serialized"/><integer name="shape_index" value="2"/></shape>)");
      ASSERT_EQ(scene.shapes.size(), 3u);
      const auto& a = std::get<TriangleMesh>(scene.shapes[0].geometry);
      const auto& b = std::get<TriangleMesh>(scene.shapes[1].geometry);
      const auto& c = std::get<TriangleMesh>(scene.shapes[2].geometry);
      EXPECT_EQ(a.positions[1], V3f(1, 0, 0)) << version << doubles;
      EXPECT_EQ(b.positions[0], V3f(2, 0, 3)) << version << doubles;
      EXPECT_EQ(a.uvs[2], V2f(0, 1));
      EXPECT_EQ(a.normals.size(), 3u);
      EXPECT_TRUE(c.normals.empty());  // the file's face-normal flag
      EXPECT_EQ(c.positions[0], V3f(5, 0, 0));
    }
  // face_normals in the scene overrides the file's vertex normals.
  Scene scene = scene_of(R"(<shape type="serialized"><string name="filename" value="m.serialized"/>
    <boolean name="face_normals" value="true"/></shape>)");
  EXPECT_TRUE(std::get<TriangleMesh>(scene.shapes[0].geometry).normals.empty());
}

TEST_F(ShapesTest, HostileSerializedFilesEndInOneLocatedError) {
  const std::string good = serialized_file({triangle_at(0), triangle_at(1)}, 4, false);
  auto error_for = [&](const std::string& bytes, int index = 0) {
    write_text(path("m.serialized"), bytes);
    return error_of(fmt::format(R"(<shape type="serialized">
  <string name="filename" value="m.serialized"/><integer name="shape_index" value="{}"/></shape>)", index));
  };
  auto expect_located = [&](const std::string& e, const std::string& what) {
    EXPECT_NE(e.find("s.xml:3: cannot read serialized mesh"), std::string::npos) << what << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << what;
  };
  ASSERT_EQ(error_for(good, 1), "");
  expect_located(error_for(""), "empty");
  expect_located(error_for("PK\x03\x04 not a mesh"), "bad magic");
  const std::string single = serialized_file({triangle_at(0)}, 4, true);
  for (std::size_t cut : {std::size_t(6), single.size() / 3, single.size() / 2, single.size() - 20})
    expect_located(error_for(single.substr(0, cut)), fmt::format("truncated at {}", cut));
  expect_located(error_for(good, 2), "index past the count");
  // An end-of-file table pointing past the file, and one claiming 2^32 - 1 meshes.
  std::string bad_offset = good;
  bad_offset[bad_offset.size() - 5] = '\x7f';
  expect_located(error_for(bad_offset, 1), "offset past the end");
  // An offset of 2^64 - 1 (found by fuzz_serialized: offset + 4 wrapped, and it read data[-1]).
  std::string wrapping_offset = good;
  for (int k = 5; k <= 12; ++k) wrapping_offset[wrapping_offset.size() - k] = '\xff';
  const std::string wrapped = error_for(wrapping_offset, 1);
  expect_located(wrapped, "offset 2^64 - 1");
  EXPECT_NE(wrapped.find("points past the meshes"), std::string::npos) << wrapped;
  std::string huge_count = good;
  for (int k = 1; k <= 4; ++k) huge_count[huge_count.size() - k] = '\xff';
  expect_located(error_for(huge_count, 7), "huge mesh count");
  // Counts far beyond what the compressed bytes can hold: refused before allocating.
  SerializedMesh liar = triangle_at(0);
  std::string lying = serialized_file({liar}, 3, false);
  {
    std::string raw;
    put<std::uint32_t>(raw, 0x1000);
    put<std::uint64_t>(raw, 1ull << 31);
    put<std::uint64_t>(raw, 1ull << 40);
    uLongf size = compressBound(uLong(raw.size()));
    std::string packed(size, '\0');
    compress(reinterpret_cast<Bytef*>(packed.data()), &size,
             reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()));
    lying = std::string("\x1c\x04\x03\x00", 4) + packed.substr(0, size);
  }
  const std::string e = error_for(lying);
  expect_located(e, "lying counts");
  EXPECT_NE(e.find("cannot fit"), std::string::npos) << e;
  // A triangle naming a vertex that does not exist; corrupt compressed bytes.
  SerializedMesh wild = triangle_at(0);
  wild.indices = {0, 1, 9};
  expect_located(error_for(serialized_file({wild}, 4, false)), "index out of range");
  std::string corrupt = good;
  for (std::size_t i = 8; i < 20; ++i) corrupt[i] = char(corrupt[i] ^ 0x5a);
  expect_located(error_for(corrupt), "corrupt zlib");
}

TEST_F(ShapesTest, InstancesPlaceOneStoredGroup) {
  write_text(path("t.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  Scene scene = scene_of(R"(
  <shape type="shapegroup" id="group">
    <shape type="sphere"><float name="radius" value="0.5"/></shape>
    <shape type="obj"><string name="filename" value="t.obj"/>
      <transform name="to_world"><translate value="0, 0, 1"/></transform>
      <bsdf type="diffuse"><rgb name="reflectance" value="0.2"/></bsdf></shape>
  </shape>
  <shape type="instance"><ref id="group"/>
    <transform name="to_world"><translate value="10, 0, 0"/></transform></shape>
  <shape type="instance"><ref id="group"/>
    <transform name="to_world"><scale value="2"/><translate value="0, 5, 0"/></transform></shape>)");
  // The group once, in its own space; a record per instance and member, in flattened order.
  ASSERT_EQ(scene.shape_groups.size(), 1u);
  ASSERT_EQ(scene.shape_groups[0].shapes.size(), 2u);
  EXPECT_EQ(std::get<TriangleMesh>(scene.shape_groups[0].shapes[1].geometry).positions[1],
            V3f(1, 0, 1));
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_EQ(scene.instances[1].first_shape, 2);
  ASSERT_EQ(scene.shapes.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const auto& placed = std::get<InstancedShape>(scene.shapes[i].geometry);
    EXPECT_EQ(placed.instance, i / 2);
    EXPECT_EQ(placed.member, i % 2);
  }
  EXPECT_EQ(scene.shapes[1].bsdf, scene.shapes[3].bsdf);  // one BSDF, shared
  EXPECT_TRUE(scene.warnings.empty() || scene.warnings[0].find("no <sensor>") != std::string::npos);
  // Traced through the instances: the second one's sphere has centre (0, 5, 0), radius 1.
  EmbreeScene embree(scene);
  RayHit hit;
  const V3f o(0.3f, 5, -10), down(0, 0, 1);
  ASSERT_TRUE(embree.intersect(o, down, kInfinity, hit));
  EXPECT_EQ(hit.shape, 2);
  SurfacePoint sp = embree.surface(hit, o, down);
  const float z = -std::sqrt(1 - 0.09f);
  EXPECT_NEAR((sp.p - V3f(0.3f, 5, z)).length(), 0, 1e-5);
  EXPECT_NEAR((sp.ng - V3f(0.3f, 0, z)).length(), 0, 1e-5);
  EXPECT_NEAR((sp.p_object - V3f(0.15f, 0, z / 2)).length(), 0, 1e-5);
  // The first one's triangle: (0,0,1) moved by its own to_world, then by 10 along x; its
  // object space is the file's.
  const V3f above(10.25f, 0.25f, 4);
  ASSERT_TRUE(embree.intersect(above, -down, kInfinity, hit));
  EXPECT_EQ(hit.shape, 1);
  EXPECT_NEAR(hit.t, 3, 1e-5);
  sp = embree.surface(hit, above, -down);
  EXPECT_NEAR((sp.p - V3f(10.25f, 0.25f, 1)).length(), 0, 1e-5);
  EXPECT_NEAR((sp.p_object - V3f(0.25f, 0.25f, 0)).length(), 0, 1e-5);
  EXPECT_TRUE(embree.occluded(above, -down, 3.1f));
  EXPECT_FALSE(embree.occluded(above, -down, 2.9f));
  EXPECT_FALSE(embree.intersect(V3f(0.25f, 0.25f, 4), -down, kInfinity, hit));  // no group at 0
  std::string e = error_of(R"(<shape type="shapegroup" id="g">
  <shape type="sphere"><emitter type="area"/></shape></shape>
  <shape type="instance"><ref id="g"/></shape>)");
  EXPECT_NE(e.find("s.xml:3: a shape in a shapegroup cannot emit"), std::string::npos) << e;
  e = error_of(R"(<shape type="shapegroup" id="g"><shape type="sphere"/></shape>
  <shape type="instance"><ref id="g"/><transform name="to_world"><scale z="0"/></transform></shape>)");
  EXPECT_NE(e.find("s.xml:3: an instance's to_world must be invertible"), std::string::npos) << e;
  e = error_of("<shape type=\"instance\"/>");
  EXPECT_NE(e.find("s.xml:2: an instance needs exactly one <ref> to a shapegroup"), std::string::npos) << e;
}

TEST_F(ShapesTest, FaceNormalsComputedNormalsAndFlippedTexCoords) {
  // A bent strip without normals: Mitsuba 3 shades it smoothly (normals computed), face_normals
  // keeps it faceted; 0.6 files keep torrey's flat shading.
  write_text(path("strip.obj"),
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 1\nv 2 1 1\nvt 0 0.25\nvt 1 0\nvt 1 1\nvt 0 1\n"
             "vt 0 0\nvt 0 0\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nf 2/2 5/5 6/6\nf 2/2 6/6 3/3\n");
  const std::string obj = R"(<shape type="obj"><string name="filename" value="strip.obj"/>{}</shape>)";
  Scene smooth = scene_of(fmt::format(fmt::runtime(obj), ""));
  const auto& mesh = std::get<TriangleMesh>(smooth.shapes[0].geometry);
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  // At the crease the normal lies between the two faces' normals (0,0,1) and (-1,0,1)/sqrt 2.
  bool crease_seen = false;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v)
    if (mesh.positions[v].x == 1) {
      crease_seen = true;
      EXPECT_LT(mesh.normals[v].x, -0.1f);
      EXPECT_GT(mesh.normals[v].z, 0.7f);
    }
  EXPECT_TRUE(crease_seen);
  EXPECT_NEAR(mesh.uvs[0].y, 0.75f, 1e-6);  // flipped by default
  Scene faceted = scene_of(fmt::format(fmt::runtime(obj),
      R"(<boolean name="face_normals" value="true"/><boolean name="flip_tex_coords" value="false"/>)"));
  const auto& flat = std::get<TriangleMesh>(faceted.shapes[0].geometry);
  EXPECT_TRUE(flat.normals.empty());
  EXPECT_NEAR(flat.uvs[0].y, 0.25f, 1e-6);
  write_text(path("old.xml"), "<scene version=\"0.6.0\">" + fmt::format(fmt::runtime(obj), "") + "</scene>");
  EXPECT_TRUE(std::get<TriangleMesh>(load_scene(path("old.xml")).shapes[0].geometry).normals.empty());
}

// Camera rays go to Embree in packets of 16 (render_scene): every lane of a full or partial
// packet must find what the single ray finds, for each kind of geometry, the user-geometry
// callbacks (disk, cylinder) taking N rays included, through an instance too, t_max honoured.
TEST_F(ShapesTest, PacketLanesFindWhatSingleRaysFind) {
  const Scene scene = scene_of(R"(
    <shape type="rectangle"><transform name="to_world"><scale value="3"/></transform></shape>
    <shape type="sphere"><point name="center" value="0.5, 0.2, 1"/>
      <float name="radius" value="0.6"/></shape>
    <shape type="disk">
      <transform name="to_world"><translate value="-1.2, 0.8, 0.5"/></transform></shape>
    <shape type="cylinder"><float name="radius" value="0.3"/>
      <transform name="to_world"><translate value="1.1, -1, 0"/></transform></shape>
    <shape type="cube">
      <transform name="to_world"><scale value="0.4"/><translate value="-1, -1, 0.6"/></transform></shape>
    <shape type="shapegroup" id="g"><shape type="disk"/>
      <shape type="sphere"><float name="radius" value="0.2"/></shape></shape>
    <shape type="instance"><ref id="g"/>
      <transform name="to_world"><translate value="1.5, 1.5, 1"/></transform></shape>)");
  const EmbreeScene embree(scene);
  Rng rng(7, 0, 0);
  int hits = 0, rays = 0;
  for (int packet = 0; packet < 400; ++packet) {
    const int count = packet % 4 == 3 ? 1 + packet % 16 : EmbreeScene::kPacketSize;  // some partial
    V3f o[EmbreeScene::kPacketSize], d[EmbreeScene::kPacketSize];
    float t_max[EmbreeScene::kPacketSize];
    const V3f eye(4 * rng.next_float() - 2, 4 * rng.next_float() - 2, 4 + rng.next_float());
    for (int k = 0; k < count; ++k) {
      o[k] = eye;
      const V3f target(4 * rng.next_float() - 2, 4 * rng.next_float() - 2, rng.next_float());
      d[k] = normalize(target - eye);
      t_max[k] = k % 5 == 4 ? 3.5f : kInfinity;
    }
    PacketHit packed[EmbreeScene::kPacketSize];
    embree.intersect_packet(count, o, d, t_max, packed);
    for (int k = 0; k < count; ++k) {
      RayHit single;
      const bool found = embree.intersect(o[k], d[k], t_max[k], single);
      ++rays;
      ASSERT_EQ(packed[k].found, found) << "packet " << packet << " lane " << k;
      if (!found) continue;
      ++hits;
      ASSERT_EQ(packed[k].hit.shape, single.shape);
      EXPECT_EQ(packed[k].hit.primitive, single.primitive);
      // The surface found, bit for bit. Embree's packet kernel for spheres rounds their t
      // otherwise than its single-ray one (measured: a few ulps), but surface() re-solves a
      // sphere's hit in double from the ray alone, so the point is the same.
      const SurfacePoint a = embree.surface(packed[k].hit, o[k], d[k]);
      const SurfacePoint b = embree.surface(single, o[k], d[k]);
      EXPECT_EQ(a.p, b.p) << "shape " << single.shape;
      EXPECT_EQ(a.ng, b.ng);
      EXPECT_EQ(a.ns, b.ns);
      EXPECT_EQ(a.uv, b.uv);
      const auto& geometry = scene.shapes[std::size_t(single.shape)].geometry;
      if (!std::holds_alternative<Sphere>(geometry) &&
          !std::holds_alternative<InstancedShape>(geometry)) {
        EXPECT_EQ(packed[k].hit.t, single.t) << "shape " << single.shape;
        EXPECT_EQ(packed[k].hit.u, single.u);
        EXPECT_EQ(packed[k].hit.v, single.v);
      }
    }
  }
  // Every kind was hit: the test is not vacuous.
  EXPECT_GT(hits, rays / 2);
  std::set<int> shapes_hit;
  for (int k = 0; k < 4000; ++k) {
    RayHit hit;
    const V3f eye(0, 0, 5), target(4 * rng.next_float() - 2, 4 * rng.next_float() - 2, 0.5f);
    if (embree.intersect(eye, normalize(target - eye), kInfinity, hit))
      shapes_hit.insert(hit.shape);
  }
  EXPECT_EQ(shapes_hit.size(), scene.shapes.size());
}

}  // namespace
}  // namespace darkroom::testing
