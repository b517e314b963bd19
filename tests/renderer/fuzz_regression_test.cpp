// Inputs the fuzz targets (tests/fuzz/) found to crash, hang or exhaust memory in the scene and
// mesh loaders, each written out here in readable form, and the confinement the scene fuzzer
// relies on. Each must end in a one-line UserError.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include "common/error.h"
#include "renderer/scene/scene_parser.h"
#include "renderer/shape/mesh_io.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class FuzzRegressionTest : public TempDirTest {
 protected:
  // The UserError message of loading `text` as s.xml with root `root` (empty when it loads).
  std::string scene_error(const std::string& text, const std::string& root = {}) {
    write_text(path("s.xml"), text);
    return load_error(path("s.xml"), {}, root);
  }
  std::string ply_error(const std::string& bytes) {
    write_text(path("m.ply"), bytes);
    try {
      load_ply(path("m.ply"), Location{"s.xml", 3});
    } catch (const UserError& e) {
      return e.what();
    }
    return {};
  }
  std::string obj_error(const std::string& text) {
    write_text(path("m.obj"), text);
    try {
      load_obj(path("m.obj"), Location{"s.xml", 3});
    } catch (const UserError& e) {
      return e.what();
    }
    return {};
  }
};

TEST_F(FuzzRegressionTest, RootKeepsIncludesAndMeshesInsideTheFolder) {
  const std::string root = dir().string();
  std::filesystem::create_directory(path("sub"));
  write_text(path("sub/inc.xml"), "<scene version=\"0.6.0\"/>");
  // Inside: loads. (A path through a sub-folder and back stays inside.)
  EXPECT_EQ(scene_error("<scene><include filename=\"sub/../sub/inc.xml\"/></scene>", root), "");
  // Outside, by a relative or an absolute name, or through a $parameter: refused, located.
  for (const std::string& name : {std::string("../outside.xml"), std::string("/dev/zero"),
                                  path("sub") + "/../../outside.xml"}) {
    const std::string e =
        scene_error("<scene>\n<include filename=\"" + name + "\"/></scene>", root);
    EXPECT_NE(e.find(path("s.xml") + ":2: "), std::string::npos) << e;
    EXPECT_NE(e.find("is outside the scene's folder"), std::string::npos) << e;
  }
  const std::string mesh = scene_error(
      "<scene><default name=\"m\" value=\"/dev/zero\"/>\n<shape type=\"ply\">\n"
      "<string name=\"filename\" value=\"$m\"/></shape></scene>",
      root);
  EXPECT_NE(mesh.find("'/dev/zero' is outside the scene's folder"), std::string::npos) << mesh;
  // Without a root, nothing changes: a file beside the folder is read.
  write_text(path("sub/s2.xml"), "<scene><include filename=\"../inc.xml\"/></scene>");
  write_text(path("inc.xml"), "<scene version=\"0.6.0\"/>");
  EXPECT_NO_THROW(load_scene(path("sub/s2.xml")));
  // ...and a device named as a PLY mesh is refused at once (it took minutes of reading /dev/zero
  // as one header line, and gigabytes, before this test's first version found it).
  const std::string device = scene_error(
      "<scene>\n<shape type=\"ply\">\n<string name=\"filename\" value=\"/dev/zero\"/></shape>"
      "</scene>");
  EXPECT_NE(device.find(":3: mesh file '/dev/zero' does not exist or is not a regular file"),
            std::string::npos)
      << device;
}

// fuzz_obj: "f 1/1 2/2 3/3 4/4" with fewer vt lines than that: tinyobjloader hands back the
// indices unchecked, and we read past the end of its texture-coordinate (or normal) list.
TEST_F(FuzzRegressionTest, ObjFaceWithTextureOrNormalIndexPastTheList) {
  const std::string vertices = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
  std::string e = obj_error(vertices + "f 1/1 2/2 3/2\n");
  EXPECT_NE(e.find("s.xml:3: mesh '" + path("m.obj") + "' has a face with a bad texture-coordinate index"),
            std::string::npos)
      << e;
  e = obj_error(vertices + "f 1/1/1 2/1/1 3/1/4\n");
  EXPECT_NE(e.find("has a face with a bad normal index"), std::string::npos) << e;
  EXPECT_EQ(obj_error(vertices + "f 1/1/1 2/1/1 3/1/1\n"), "");  // the same, well formed
}

const char* const kPlyTriangleHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n";

// fuzz_ply: a face index of -32768 (a short) was converted to uint32 (undefined behaviour); a
// fractional one was truncated, a negative list length read as empty. Now each is an error.
TEST_F(FuzzRegressionTest, PlyNegativeFractionalIndicesAndBadListLengths) {
  EXPECT_EQ(ply_error(std::string(kPlyTriangleHeader) + "3 0 1 2\n"), "");
  std::string e = ply_error(std::string(kPlyTriangleHeader) + "3 0 1 -32768\n");
  EXPECT_NE(e.find("s.xml:3: PLY '" + path("m.ply") + "' has a face with vertex index -32768"),
            std::string::npos)
      << e;
  e = ply_error(std::string(kPlyTriangleHeader) + "3 0 1 1.5\n");
  EXPECT_NE(e.find("has a face with vertex index 1.5"), std::string::npos) << e;
  e = ply_error(std::string(kPlyTriangleHeader) + "-1\n");
  EXPECT_NE(e.find("has a list of length -1 in element 'face'"), std::string::npos) << e;
  e = ply_error(std::string(kPlyTriangleHeader) + "1e30 0 1 2\n");
  EXPECT_NE(e.find("has a list of length 1e+30"), std::string::npos) << e;
}

// fuzz_ply: "element vertex 3000000000" with no property: nothing to read, so nothing bounded
// the loop, which filled memory with (0, 0, 0) vertices. Shown here with a harmless count.
TEST_F(FuzzRegressionTest, PlyVertexElementWithoutProperties) {
  const std::string e = ply_error("ply\nformat ascii 1.0\nelement vertex 5\nend_header\n");
  EXPECT_NE(e.find("element vertex has no properties"), std::string::npos) << e;
}

// Found by reading the loader while writing fuzz_scene, confirmed with it (a timeout, then out of
// memory): <default>s built from earlier ones double a value per line.
TEST_F(FuzzRegressionTest, DefaultsThatDoubleAValueOnEveryLine) {
  std::string text = "<scene version=\"0.6.0\">\n<default name=\"a0\" value=\"0123456789\"/>\n";
  // 16 lines, not 40: without the limit this one only loads (a 640 KB value), harmlessly.
  for (int i = 1; i <= 16; ++i)
    text += fmt::format("<default name=\"a{}\" value=\"$a{}$a{}\"/>\n", i, i - 1, i - 1);
  const std::string e = scene_error(text + "</scene>\n");
  // 10 * 2^13 bytes is the first value over 64 KiB: the <default> of a13, on line 15.
  EXPECT_NE(e.find(path("s.xml") + ":15: attribute 'value' is longer than 64 KiB"),
            std::string::npos)
      << e;
}

// Also found by reading: the include depth limit stops cycles, but files that each include the
// next twice are read 2^n times (n = 25: 32 million reads, for a few hundred bytes of XML).
TEST_F(FuzzRegressionTest, IncludesRepeatedExponentially) {
  for (int i = 0; i < 11; ++i)  // 2^11 reads: over the limit, yet quick without it
    write_text(path(fmt::format("f{}.xml", i)),
               fmt::format("<scene><include filename=\"f{0}.xml\"/>\n<include "
                           "filename=\"f{0}.xml\"/></scene>",
                           i + 1));
  write_text(path("f11.xml"), "<scene/>");
  const std::string e = scene_error("<scene><include filename=\"f0.xml\"/></scene>");
  EXPECT_NE(e.find("more than 1000 files included"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
