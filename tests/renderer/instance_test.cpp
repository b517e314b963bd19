// shapegroup + instance traced as Embree instances: the same images, AOVs and textures as the
// equivalent scene with every shape placed by its own to_world (the flattened scene), and right
// normals under a non-uniform scale (a convex diffuse object in a uniform background returns
// its albedo).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "renderer/embree_scene.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// A closed latitude-longitude mesh around the origin, radius 1 + bump * sin(3 theta) cos(2 phi)
// (bump 0: a tessellated unit sphere, convex), with uvs and, unless face_normals, the smooth
// normals of the exact surface written into the file.
std::string lat_long_obj(int rings, int segments, double bump) {
  auto radius = [&](double theta, double phi) {
    return 1 + bump * std::sin(3 * theta) * std::cos(2 * phi);
  };
  std::string obj;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j <= segments; ++j) {
      const double theta = kPiD * i / rings, phi = 2 * kPiD * j / segments;
      const double r = radius(theta, phi);
      const double x = std::sin(theta) * std::cos(phi), y = std::sin(theta) * std::sin(phi),
                   z = std::cos(theta);
      obj += fmt::format("v {} {} {}\nvt {} {}\n", r * x, r * y, r * z, double(j) / segments,
                         double(i) / rings);
      // Normal by finite differences of the surface (exact enough for shading).
      const double h = 1e-5;
      auto point = [&](double t, double p) {
        const double rr = radius(t, p);
        return std::array<double, 3>{rr * std::sin(t) * std::cos(p), rr * std::sin(t) * std::sin(p),
                                     rr * std::cos(t)};
      };
      const double t0 = std::clamp(theta, h, kPiD - h);
      auto a = point(t0 + h, phi), b = point(t0 - h, phi), c = point(t0, phi + h),
           d = point(t0, phi - h);
      double dt[3], dp[3];
      for (int k = 0; k < 3; ++k) {
        dt[k] = a[k] - b[k];
        dp[k] = c[k] - d[k];
      }
      obj += fmt::format("vn {} {} {}\n", dt[1] * dp[2] - dt[2] * dp[1],
                         dt[2] * dp[0] - dt[0] * dp[2], dt[0] * dp[1] - dt[1] * dp[0]);
    }
  auto vertex = [&](int i, int j) { return i * (segments + 1) + j + 1; };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1),
                d = vertex(i, j + 1);
      if (i > 0) obj += fmt::format("f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", a, b, d);
      if (i < rings - 1) obj += fmt::format("f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", b, c, d);
    }
  return obj;
}

// One shape of a group: its XML with the transform elements `own` of its to_world, then `more`
// (an instance's): as a group member more is empty, flattened it is the instance's.
struct Member {
  std::string open, inner, own;  // "<shape type=...>", what follows the transform
  std::string xml(const std::string& more) const {
    return open + "<transform name=\"to_world\">" + own + more + "</transform>" + inner +
           "</shape>\n";
  }
};

// The same members placed by instances (one transform each), or each member flattened.
std::string placed(const std::vector<Member>& members, const std::vector<std::string>& instances,
                   bool instanced) {
  std::string body;
  if (instanced) {
    body += "<shape type=\"shapegroup\" id=\"group\">\n";
    for (const Member& m : members) body += m.xml("");
    body += "</shape>\n";
    for (const std::string& t : instances)
      body += "<shape type=\"instance\"><ref id=\"group\"/><transform name=\"to_world\">" + t +
              "</transform></shape>\n";
  } else {
    for (const std::string& t : instances)
      for (const Member& m : members) body += m.xml(t);
  }
  return body;
}

const std::string kMarble =
    R"(<bsdf type="diffuse" id="marble"><texture type="marble" name="reflectance">
    <float name="scale" value="2"/><rgb name="color0" value="0.9, 0.8, 0.7"/>
    <rgb name="color1" value="0.1, 0.2, 0.4"/></texture></bsdf>
  <bsdf type="diffuse" id="grey"><rgb name="reflectance" value="0.6, 0.5, 0.4"/></bsdf>
)";

class InstanceTest : public TempDirTest {
 protected:
  Image render(const std::string& file, const std::string& camera_origin, float fov,
               const std::string& body, const RenderSettings& settings) {
    write_text(path(file), scene_xml(24, 18, camera_origin, "0,0,0", "0,0,1", fov, body, -1, true));
    return render_scene(load_scene(path(file)), settings).image;
  }
};

// Largest difference of two images over all channels, relative to max(1, |value|).
double largest_difference(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(a.channel_names, b.channel_names);
  double largest = 0;
  for (std::size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    largest = std::max(largest, std::fabs(double(a.pixels[i]) - b.pixels[i]) /
                                    std::max(1.0, std::fabs(double(a.pixels[i]))));
  return largest;
}

TEST_F(InstanceTest, RendersAsTheFlattenedScene) {
  write_text(path("lumpy.obj"), lat_long_obj(16, 24, 0.2));
  // A smooth textured mesh, an analytic sphere and disk, under rotations, uniform scales,
  // translations and a mirror; a floor and an area light; full paths with MIS.
  const std::vector<Member> members = {
      {R"(<shape type="obj"><string name="filename" value="lumpy.obj"/>)", R"(<ref id="marble"/>)",
       R"(<rotate z="1" angle="20"/><translate value="0, 0, 0.3"/>)"},
      {R"(<shape type="sphere"><float name="radius" value="0.4"/>)", R"(<ref id="grey"/>)",
       R"(<translate value="1.3, 0, 0"/>)"},
      {R"(<shape type="disk">)", R"(<ref id="grey"/>)",
       R"(<scale value="0.5"/><rotate x="1" angle="60"/><translate value="-1.3, 0.2, 0"/>)"},
  };
  const std::vector<std::string> instances = {
      R"(<rotate x="1" y="1" angle="35"/><scale value="1.2"/><translate value="-1, 1, 0"/>)",
      R"(<rotate z="1" angle="-70"/><scale value="0.8"/><translate value="1.5, -1, 0.2"/>)",
      R"(<rotate y="1" angle="180"/><translate value="0, -3, 1"/>)",
      R"(<scale x="-1"/><translate value="3, 2, 0"/>)"};  // a mirror: front sides must stay
  const std::string rest = kMarble + R"(
  <shape type="rectangle"><transform name="to_world"><scale value="10"/>
    <translate value="0, 0, -1.6"/></transform><ref id="grey"/></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="1.5"/><rotate x="1" angle="180"/>
    <translate value="0, 0, 5"/></transform>
    <emitter type="area"><rgb name="radiance" value="4"/></emitter></shape>
  <emitter type="constant"><rgb name="radiance" value="0.2"/></emitter>
)";
  RenderSettings settings;
  settings.spp = 16;
  settings.seed = 5;
  settings.aov_albedo = settings.aov_normal = true;
  const Image flat =
      render("flat.xml", "2,-9,6", 45, rest + placed(members, instances, false), settings);
  const Image inst =
      render("inst.xml", "2,-9,6", 45, rest + placed(members, instances, true), settings);
  const double largest = largest_difference(flat, inst);
  fmt::print("instanced vs flattened: largest relative pixel difference {:.3g}\n", largest);
  EXPECT_LT(largest, 1e-4);  // float rounding of the transforms, through every bounce
  for (int c = 0; c < 3; ++c) {
    const double a = channel_stats(flat, c).mean, b = channel_stats(inst, c).mean;
    EXPECT_NEAR(a, b, 1e-5 * a) << c;
  }
  // The picture is not empty: the instances and the floor are lit.
  EXPECT_GT(channel_stats(flat, 0).mean, 0.05);
}

// A convex diffuse object of albedo rho in radiance 1 returns rho: with BSDF sampling alone
// every sample, so every pixel, is exactly rho. A wrongly transformed normal sends some samples
// into the object (one-sided diffuse: black from inside) or gives the wrong cosine.
TEST_F(InstanceTest, NonUniformScaleKeepsNormalsRight) {
  write_text(path("ball.obj"), lat_long_obj(24, 48, 0));
  const std::string bsdf = R"(<bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf>)";
  const std::string transform =
      R"(<scale x="0.6" y="1.7" z="1.1"/><rotate x="1" y="2" z="0.5" angle="40"/>)";
  for (
      const std::string shape :
      {R"(<shape type="obj"><string name="filename" value="ball.obj"/><boolean name="face_normals" value="true"/>)",
       R"(<shape type="sphere">)"}) {
    const std::string body = "<shape type=\"shapegroup\" id=\"g\">" + shape + bsdf +
                             "</shape></shape><shape type=\"instance\"><ref id=\"g\"/>"
                             "<transform name=\"to_world\">" +
                             transform +
                             "</transform></shape>"
                             "<emitter type=\"constant\"/>";
    for (LightStrategy strategy : {LightStrategy::BsdfOnly, LightStrategy::Mis}) {
      RenderSettings settings;
      settings.spp = 32;
      settings.strategy = strategy;
      // Close enough that the object fills the view.
      const Image image = render("furnace.xml", "0,-4,0", 8, body, settings);
      const ChannelStats s = channel_stats(image, 0);
      fmt::print("instanced furnace {} strategy {}: {:.6f} +- {:.6f} (exact 0.6)\n",
                 shape.substr(0, 25), int(strategy), s.mean, s.standard_error);
      if (strategy == LightStrategy::BsdfOnly) {
        for (int y = 0; y < image.height; ++y)
          for (int x = 0; x < image.width; ++x)
            ASSERT_NEAR(image.pixel(x, y)[0], 0.6, 1e-5) << shape << " pixel " << x << "," << y;
      } else {
        EXPECT_NEAR(s.mean, 0.6, 4 * s.standard_error + 1e-5) << shape;
      }
    }
  }
}

// Marble looks at the object-space point: an instanced marble ball under rotation and
// non-uniform scale shows the flattened ball's veins (each BSDF-sampled furnace sample is the
// marble colour at the hit), and its normal AOV is the flattened one.
TEST_F(InstanceTest, MarbleAndNormalsOfAnInstanceAreTheFlattenedOnes) {
  write_text(path("ball.obj"), lat_long_obj(24, 48, 0));
  const std::vector<Member> members = {
      {R"(<shape type="obj"><string name="filename" value="ball.obj"/><boolean name="face_normals" value="true"/>)",
       R"(<ref id="marble"/>)", R"(<rotate z="1" angle="30"/><translate value="0.2, 0, 0"/>)"}};
  const std::vector<std::string> instances = {
      R"(<scale x="0.6" y="1.7" z="1.1"/><rotate x="1" y="2" z="0.5" angle="40"/>)"};
  RenderSettings settings;
  settings.spp = 8;
  settings.strategy = LightStrategy::BsdfOnly;
  settings.aov_normal = true;
  const std::string rest = kMarble + "<emitter type=\"constant\"/>";
  const Image flat =
      render("flat.xml", "0,-6,0", 25, rest + placed(members, instances, false), settings);
  const Image inst =
      render("inst.xml", "0,-6,0", 25, rest + placed(members, instances, true), settings);
  const double largest = largest_difference(flat, inst);
  fmt::print("marble instanced vs flattened: largest relative pixel difference {:.3g}\n", largest);
  EXPECT_LT(largest, 1e-4);
  // Veins of both colours are seen, and the normals vary: the comparison is not of flat images.
  float lo = 1, hi = 0, nlo = 1, nhi = -1;
  const int nx = inst.channel_index("normal.X");
  ASSERT_GE(nx, 0);
  for (int y = 0; y < inst.height; ++y)
    for (int x = 0; x < inst.width; ++x) {
      lo = std::min(lo, inst.pixel(x, y)[2]);
      hi = std::max(hi, inst.pixel(x, y)[2]);
      nlo = std::min(nlo, inst.pixel(x, y)[nx]);
      nhi = std::max(nhi, inst.pixel(x, y)[nx]);
    }
  EXPECT_GT(hi - lo, 0.1);
  EXPECT_GT(nhi - nlo, 0.5);
}

// The camera-ray packets (Sobol) and uv textures under instance transforms: a checkerboard in
// the mesh's uv, instanced under rotations, a uniform scale and a mirror, renders as its
// flattened copies, with its albedo AOV (the checks) and normal AOV. Packets trace the
// instances' camera rays through Embree's 16-wide kernel, single rays the rest of the path.
// (Under a non-uniform scale smooth shading normals differ by design, as in Mitsuba: a
// flattened copy's vertex normals are transformed and normalised one by one, an instance's are
// interpolated in its own space and then transformed: 1% apart here with x, y, z scaled by 0.7,
// 1.3, 0.9.)
TEST_F(InstanceTest, PacketsAndUvTexturesOfInstancesAreTheFlattenedOnes) {
  write_text(path("lumpy.obj"), lat_long_obj(16, 24, 0.2));
  const std::string rest = kMarble + R"(
  <bsdf type="diffuse" id="checks"><texture type="checkerboard" name="reflectance">
    <rgb name="color0" value="0.9, 0.7, 0.2"/><rgb name="color1" value="0.1, 0.3, 0.8"/>
    <transform name="to_uv"><scale x="3" y="2"/></transform></texture></bsdf>
  <emitter type="constant"><rgb name="radiance" value="0.5"/></emitter>
  <shape type="sphere"><point name="center" x="0" y="0" z="8"/><float name="radius" value="1"/>
    <emitter type="area"><rgb name="radiance" value="6"/></emitter></shape>
)";
  const std::vector<Member> members = {
      {R"(<shape type="obj"><string name="filename" value="lumpy.obj"/>)", R"(<ref id="checks"/>)",
       R"(<rotate z="1" angle="25"/>)"}};
  const std::vector<std::string> instances = {
      R"(<scale value="0.8"/><rotate x="1" angle="30"/><translate value="-1.4, 0, 0"/>)",
      R"(<rotate y="1" angle="120"/><translate value="1.2, 0.5, 0.3"/>)",
      R"(<scale y="-1"/><translate value="0, 2.2, -0.2"/>)"};
  RenderSettings settings;
  settings.spp = 8;
  settings.seed = 3;
  settings.sampler = SamplerKind::Sobol;
  settings.aov_albedo = settings.aov_normal = true;
  const Image flat =
      render("flat.xml", "0,-8,3", 40, rest + placed(members, instances, false), settings);
  const Image inst =
      render("inst.xml", "0,-8,3", 40, rest + placed(members, instances, true), settings);
  const double largest = largest_difference(flat, inst);
  fmt::print("uv checks, packets: instanced vs flattened largest relative difference {:.3g}\n",
             largest);
  // Float rounding: the flattened copies' vertices are transformed once, the instance's rays
  // into its space at every hit, so hit points and barycentrics differ in their last bits.
  EXPECT_LT(largest, 1e-4);
  // Both colours of the checks are seen in the albedo AOV.
  const int albedo_b = inst.channel_index("albedo.B");
  ASSERT_GE(albedo_b, 0);
  float lo = 1, hi = 0;
  for (int y = 0; y < inst.height; ++y)
    for (int x = 0; x < inst.width; ++x)
      if (inst.pixel(x, y)[albedo_b] > 0) {
        lo = std::min(lo, inst.pixel(x, y)[albedo_b]);
        hi = std::max(hi, inst.pixel(x, y)[albedo_b]);
      }
  EXPECT_LT(lo, 0.3);
  EXPECT_GT(hi, 0.7);
}

// Memory of N instances of one mesh: the group's mesh is stored and given a BVH once, so the
// Scene's vertices and Embree's bytes stay those of one copy plus a small record per instance,
// where N flattened copies take N times both.
TEST_F(InstanceTest, MemoryDoesNotGrowWithTheInstanceCount) {
  write_text(path("rock.obj"), lat_long_obj(40, 80, 0.2));  // 6320 triangles
  const std::vector<Member> members = {
      {R"(<shape type="obj"><string name="filename" value="rock.obj"/>)", R"(<ref id="grey"/>)",
       ""}};
  struct Footprint {
    std::size_t vertices = 0;
    std::int64_t bvh_bytes = 0;
  };
  auto footprint = [&](int count, bool instanced) {
    std::vector<std::string> instances;
    for (int i = 0; i < count; ++i)
      instances.push_back(fmt::format(R"(<translate value="{}, {}, 0"/>)", 3 * (i % 10), 3 * (i / 10)));
    const std::string file = fmt::format("{}_{}.xml", instanced ? "inst" : "flat", count);
    write_text(path(file), scene_xml(8, 8, "0,-30,30", "0,0,0", "0,0,1", 45,
                                     kMarble + placed(members, instances, instanced), -1, true));
    const Scene scene = load_scene(path(file));
    Footprint f;
    auto add = [&](const std::vector<Shape>& shapes) {
      for (const Shape& shape : shapes)
        if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry))
          f.vertices += mesh->positions.size();
    };
    add(scene.shapes);
    for (const ShapeGroup& group : scene.shape_groups) add(group.shapes);
    f.bvh_bytes = EmbreeScene(scene).bvh_bytes();
    return f;
  };
  const Footprint one = footprint(1, true), many = footprint(100, true),
                  flat = footprint(100, false);
  fmt::print("Embree bytes: 1 instance {}, 100 instances {}, 100 flattened copies {}\n",
             one.bvh_bytes, many.bvh_bytes, flat.bvh_bytes);
  EXPECT_EQ(many.vertices, one.vertices);
  EXPECT_EQ(flat.vertices, 100 * one.vertices);
  ASSERT_GT(one.bvh_bytes, 0);  // the memory monitor counts
  // A top-level node and an instance record are tens of bytes each, the mesh's BVH ~64 bytes a
  // triangle (400 KB here).
  EXPECT_LT(many.bvh_bytes, one.bvh_bytes + 100 * 1024);
  EXPECT_GT(flat.bvh_bytes, 50 * one.bvh_bytes);
}

}  // namespace
}  // namespace darkroom::testing
