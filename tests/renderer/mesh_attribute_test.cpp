// Mesh attributes: how a PLY element's properties group into attributes (Mitsuba 3's naming
// rules), what the PLY loader keeps of them (a face's values on each of its triangles), the
// mesh_attribute texture's lookup (a face's value, vertices interpolated), and the scene errors
// for attributes a shape does not have.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "renderer/shape/mesh_io.h"
#include "renderer/shape/ply_attributes.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

// "name: properties" per group, for readable expectations.
std::vector<std::string> groups(const std::string& element, const std::vector<std::string>& names,
                                const std::set<std::string>& reserved = {}) {
  std::vector<std::string> out;
  for (const PlyAttributeGroup& g : group_ply_attributes(element, names, reserved)) {
    std::string s = g.name + ":";
    for (int p : g.properties) s += " " + names[std::size_t(p)];
    out.push_back(s);
  }
  return out;
}

using Strings = std::vector<std::string>;

TEST(PlyAttributesTest, MitsubasNamingRules) {
  const std::set<std::string> vertex_reserved{"x", "y", "z", "nx", "ny", "nz", "u", "v"};
  // mitsuba-data's sphere_attribute.ply.
  EXPECT_EQ(groups("vertex", {"x", "y", "z", "nx", "ny", "nz", "u", "v", "color_0", "color_1",
                              "color_2"},
                   vertex_reserved),
            Strings({"vertex_color: color_0 color_1 color_2"}));
  EXPECT_EQ(groups("face", {"color_0", "color_1", "color_2", "weight_0"}),
            Strings({"face_color: color_0 color_1 color_2", "face_weight: weight_0"}));
  // Unprefixed colours, in either spelling (alpha left out), wherever they stand.
  EXPECT_EQ(groups("vertex", {"x", "r", "y", "g", "b"}, {"x", "y"}),
            Strings({"vertex_color: r g b"}));
  EXPECT_EQ(groups("vertex", {"red", "green", "blue", "alpha"}),
            Strings({"vertex_color: red green blue"}));
  // Each suffix sequence from its start; r g b names a colour.
  EXPECT_EQ(groups("vertex", {"p_x", "p_y", "p_z", "q_1", "q_2", "q_3", "albedo_r", "albedo_g",
                              "albedo_b", "w_0"}),
            Strings({"vertex_p: p_x p_y p_z", "vertex_q: q_1 q_2 q_3",
                     "vertex_albedo_color: albedo_r albedo_g albedo_b", "vertex_w: w_0"}));
  // Left out: 2 or 4 fields, a sequence broken or not started at its first letter, no or a
  // long suffix, a prefix's second run.
  EXPECT_EQ(groups("vertex", {"two_x", "two_y"}), Strings());
  EXPECT_EQ(groups("vertex", {"four_0", "four_1", "four_2", "four_3"}), Strings());
  EXPECT_EQ(groups("vertex", {"a_x", "a_z", "a_y"}), Strings());
  EXPECT_EQ(groups("vertex", {"b_y", "b_z"}), Strings());
  EXPECT_EQ(groups("vertex", {"plain", "long_xy"}), Strings());
  EXPECT_EQ(groups("vertex", {"c_0", "d_0", "c_1"}), Strings({"vertex_c: c_0", "vertex_d: d_0"}));
}

class MeshAttributeTest : public TempDirTest {};

// A square of two vertex colours, as one quad face (fanned into two triangles) and a triangle.
const char* kPly = R"(ply
format ascii 1.0
element vertex 5
property float x
property float y
property float z
property float color_0
property float color_1
property float color_2
element face 2
property list uchar int vertex_indices
property float weight_0
end_header
0 0 0 1 0 0
1 0 0 0 1 0
1 1 0 0 0 1
0 1 0 1 1 1
2 0 0 0.5 0.5 0.5
4 0 1 2 3 0.25
3 1 4 2 0.75
)";

// kPly in binary_little_endian: the vertices as fixed-size records (read in blocks), the faces
// value by value.
std::string binary_ply() {
  std::string out = std::string(kPly).substr(0, std::string(kPly).find("end_header"));
  out.replace(out.find("ascii"), 5, "binary_little_endian");
  out += "end_header\n";
  auto put_float = [&](float v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  auto put_int = [&](std::int32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  const float vertices[5][6] = {{0, 0, 0, 1, 0, 0}, {1, 0, 0, 0, 1, 0}, {1, 1, 0, 0, 0, 1},
                                {0, 1, 0, 1, 1, 1}, {2, 0, 0, 0.5f, 0.5f, 0.5f}};
  for (const auto& v : vertices)
    for (float f : v) put_float(f);
  out += char(4);
  for (int i : {0, 1, 2, 3}) put_int(i);
  put_float(0.25f);
  out += char(3);
  for (int i : {1, 4, 2}) put_int(i);
  put_float(0.75f);
  return out;
}

TEST_F(MeshAttributeTest, PlyLoaderKeepsVertexAndFaceAttributes) {
  write_text(path("m.ply"), kPly);
  write_text(path("b.ply"), binary_ply());
  const TriangleMesh binary = load_ply(path("b.ply"), Location{"s.xml", 1});
  const TriangleMesh mesh = load_ply(path("m.ply"), Location{"s.xml", 1});
  ASSERT_EQ(binary.attributes.size(), mesh.attributes.size());
  for (std::size_t a = 0; a < mesh.attributes.size(); ++a) {
    EXPECT_EQ(binary.attributes[a].name, mesh.attributes[a].name);
    EXPECT_EQ(binary.attributes[a].values, mesh.attributes[a].values) << mesh.attributes[a].name;
  }
  EXPECT_EQ(binary.positions, mesh.positions);
  ASSERT_EQ(mesh.triangle_count(), 3u);
  ASSERT_EQ(mesh.attributes.size(), 2u);
  const MeshAttribute* color = find_mesh_attribute(mesh.attributes, "vertex_color");
  const MeshAttribute* weight = find_mesh_attribute(mesh.attributes, "face_weight");
  ASSERT_TRUE(color && weight);
  EXPECT_EQ(color->channels, 3);
  EXPECT_EQ(color->values.size(), 15u);
  EXPECT_EQ(color->values[3 * 2 + 2], 1.0f);  // vertex 2's blue
  EXPECT_EQ(weight->channels, 1);
  EXPECT_EQ(weight->values, (std::vector<float>{0.25f, 0.25f, 0.75f}));  // the quad's twice
  // Positions are read as before, attributes aside.
  EXPECT_EQ(mesh.positions[4], V3f(2, 0, 0));

  // Lookups: a face's value on its triangles; vertices interpolated by the barycentrics.
  MeshAttributeSite site{&mesh.attributes, 2, {1, 4, 2}, V2f(0.25f, 0.5f)};
  EXPECT_EQ(eval_mesh_attribute("face_weight", site), Color(0.75f));
  const Color c = eval_mesh_attribute("vertex_color", site);  // 0.25 v1... weights .25 .25 .5
  EXPECT_NEAR(c.x, 0.25f * 0 + 0.25f * 0.5f + 0.5f * 0, 1e-6f);
  EXPECT_NEAR(c.y, 0.25f * 1 + 0.25f * 0.5f + 0.5f * 0, 1e-6f);
  EXPECT_NEAR(c.z, 0.25f * 0 + 0.25f * 0.5f + 0.5f * 1, 1e-6f);
  EXPECT_EQ(eval_mesh_attribute("vertex_missing", site), Color(0));
  // mesh_surface hands the site to texture lookups.
  const SurfacePoint sp = mesh_surface(mesh, 2, 0.25f, 0.5f, false);
  EXPECT_EQ(sp.texture_coords().mesh.triangle, 2u);
  EXPECT_EQ(eval_mesh_attribute("vertex_color", sp.texture_coords().mesh), c);
}

TEST_F(MeshAttributeTest, SceneTexturesAndErrors) {
  write_text(path("m.ply"), kPly);
  auto scene = [&](const std::string& name, const std::string& shape) {
    return fmt::format(R"(<scene version="3.0.0">
  <texture type="mesh_attribute" id="t"><string name="name" value="{}"/>
    <float name="scale" value="2"/></texture>
  <bsdf type="diffuse" id="b"><ref name="reflectance" id="t"/></bsdf>
  {}
</scene>)",
                       name, shape);
  };
  const std::string ply = R"(<shape type="ply"><string name="filename" value="m.ply"/><ref id="b"/></shape>)";
  write_text(path("ok.xml"), scene("face_weight", ply));
  const Scene ok = load_scene(path("ok.xml"));
  const auto& texture = std::get<DiffuseBsdf>(ok.bsdfs.at(ok.shapes.at(0).bsdf).model).reflectance;
  EXPECT_EQ(std::get<MeshAttributeTexture>(texture).scale, 2.0f);
  write_text(path("missing.xml"), scene("vertex_weight", ply));
  std::string e = load_error(path("missing.xml"));
  EXPECT_NE(e.find("shape 'ply' has no mesh attribute 'vertex_weight'"), std::string::npos) << e;
  EXPECT_NE(e.find("it has: vertex_color, face_weight"), std::string::npos) << e;
  write_text(path("sphere.xml"), scene("face_weight", R"(<shape type="sphere"><ref id="b"/></shape>)"));
  e = load_error(path("sphere.xml"));
  EXPECT_NE(e.find("shape 'sphere' has no mesh attribute 'face_weight' for its BSDF's "
                   "mesh_attribute texture (it has: none)"),
            std::string::npos)
      << e;
  write_text(path("name.xml"), scene("weight", ply));
  e = load_error(path("name.xml"));
  EXPECT_NE(e.find("mesh_attribute 'name' must start with vertex_ or face_"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
