// Mitsuba 3's XML forms: <path> search folders, <alias>, the value= forms of points and
// transforms, 3x3 matrices, lookat without up, spectrum files, and the errors Mitsuba 3 would
// give (unknown elements, duplicate ids) named by file and line.
#include <gtest/gtest.h>

#include <filesystem>

#include "common/error.h"
#include "renderer/scene/xml_document.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class Mitsuba3XmlTest : public TempDirTest {
 protected:
  std::string error_of(const std::string& text, const std::string& root = {}) {
    write_text(path("s.xml"), text);
    return load_error(path("s.xml"), {}, root);
  }
  // One triangle whose x coordinates are all `x`: tells apart which file was found.
  void write_triangle(const std::string& name, float x) {
    write_text(path(name), fmt::format("v {0} 0 0\nv {0} 1 0\nv {0} 0 1\nf 1 2 3\n", x));
  }
  // The warnings other than the one about a missing <sensor> (these scenes have none).
  static std::vector<std::string> warnings(const Scene& scene) {
    std::vector<std::string> out;
    for (const std::string& w : scene.warnings)
      if (w.find("no <sensor>") == std::string::npos) out.push_back(w);
    return out;
  }
  static float first_x(const Scene& scene, std::size_t shape) {
    return std::get<TriangleMesh>(scene.shapes.at(shape).geometry).positions.at(0).x;
  }
};

TEST_F(Mitsuba3XmlTest, PathFoldersAreSearchedBeforeTheSceneFolder) {
  std::filesystem::create_directories(path("meshes"));
  std::filesystem::create_directories(path("more"));
  std::filesystem::create_directories(path("inc"));
  write_triangle("meshes/a.obj", 1);
  write_triangle("more/a.obj", 2);
  write_triangle("more/b.obj", 3);
  write_triangle("c.obj", 4);
  write_triangle("more/c.obj", 5);
  // The included file names a mesh found through the scene's <path>, and one beside itself.
  write_triangle("inc/d.obj", 6);
  write_text(path("inc/part.xml"), R"(<scene version="3.0.0">
  <shape type="obj"><string name="filename" value="b.obj"/></shape>
  <shape type="obj"><string name="filename" value="d.obj"/></shape>
</scene>)");
  write_text(path("s.xml"), R"(<scene version="3.0.0">
  <path value="more"/>
  <path value="meshes"/>
  <shape type="obj"><string name="filename" value="a.obj"/></shape>
  <shape type="obj"><string name="filename" value="c.obj"/></shape>
  <include filename="part.xml"/>
  <path value="inc"/>
</scene>)");
  // <include filename="part.xml"> is found only after <path value="inc"/>: Mitsuba reads in
  // document order, so here it is missing, and the error names the line.
  try {
    load_scene(path("s.xml"));
    ADD_FAILURE() << "the include resolved before its <path>";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("s.xml:6:"), std::string::npos) << e.what();
  }
  write_text(path("s.xml"), R"(<scene version="3.0.0">
  <path value="more"/>
  <path value="meshes"/>
  <path value="inc"/>
  <shape type="obj"><string name="filename" value="a.obj"/></shape>
  <shape type="obj"><string name="filename" value="c.obj"/></shape>
  <include filename="part.xml"/>
</scene>)");
  Scene scene = load_scene(path("s.xml"));
  ASSERT_EQ(scene.shapes.size(), 4u);
  EXPECT_EQ(first_x(scene, 0), 1);  // the later <path> first, as Mitsuba prepends
  EXPECT_EQ(first_x(scene, 1), 5);  // the <path> folders before the scene's own, as Mitsuba
  EXPECT_EQ(first_x(scene, 2), 3);  // from the included file, through the scene's <path>
  EXPECT_EQ(first_x(scene, 3), 6);  // beside the included file
  EXPECT_TRUE(warnings(scene).empty()) << warnings(scene)[0];
  // The hash covers the file found.
  const std::string hash = scene.hash;
  write_triangle("meshes/a.obj", 7);
  EXPECT_NE(load_scene(path("s.xml")).hash, hash);
}

// Runs load_scene with the working directory set to `cwd`, then restores it.
Scene load_from(const std::string& cwd, const std::string& scene, const std::string& root = {}) {
  const std::filesystem::path before = std::filesystem::current_path();
  std::filesystem::current_path(cwd);
  try {
    Scene loaded = load_scene(scene, {}, root);
    std::filesystem::current_path(before);
    return loaded;
  } catch (...) {
    std::filesystem::current_path(before);
    throw;
  }
}

TEST_F(Mitsuba3XmlTest, TheWorkingDirectoryIsSearchedLastAndNeverForUntrustedScenes) {
  // A scene meant to be rendered from its parent folder names "meshes/m.obj" relative to it.
  std::filesystem::create_directories(path("scenes"));
  std::filesystem::create_directories(path("meshes"));
  std::filesystem::create_directories(path("elsewhere"));
  write_triangle("meshes/m.obj", 8);
  write_text(path("scenes/s.xml"), R"(<scene version="3.0.0">
  <shape type="obj"><string name="filename" value="meshes/m.obj"/></shape></scene>)");
  EXPECT_EQ(first_x(load_from(dir().string(), path("scenes/s.xml")), 0), 8);
  try {
    load_from(path("elsewhere"), path("scenes/s.xml"));
    ADD_FAILURE() << "found from another working directory";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("s.xml:2:"), std::string::npos) << e.what();
  }
  // With a confinement root the working directory is not a candidate.
  try {
    load_from(dir().string(), path("scenes/s.xml"), path("scenes"));
    ADD_FAILURE() << "an untrusted scene read the working directory";
  } catch (const UserError& e) {
    EXPECT_NE(std::string(e.what()).find("s.xml:2:"), std::string::npos) << e.what();
  }
  // Beside the scene file wins over the working directory.
  std::filesystem::create_directories(path("scenes/meshes"));
  write_triangle("scenes/meshes/m.obj", 9);
  EXPECT_EQ(first_x(load_from(dir().string(), path("scenes/s.xml")), 0), 9);
}

TEST_F(Mitsuba3XmlTest, PathFoldersMustExistAndStayInsideRoot) {
  std::string e = error_of("<scene version=\"3.0.0\">\n<path value=\"nowhere\"/></scene>");
  EXPECT_NE(e.find("s.xml:2: <path> folder"), std::string::npos) << e;
  EXPECT_NE(e.find("does not exist"), std::string::npos) << e;
  std::filesystem::create_directories(path("inside"));
  const std::string root = path("inside");
  write_text(path("inside/s.xml"), "<scene version=\"3.0.0\">\n<path value=\"..\"/></scene>");
  try {
    load_scene(path("inside/s.xml"), {}, root);
    ADD_FAILURE() << "a <path> outside root was accepted";
  } catch (const UserError& err) {
    EXPECT_NE(std::string(err.what()).find("s.xml:2: "), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("outside the scene's folder"), std::string::npos);
  }
  // A file found through a <path> folder inside root is read; one named outside is refused.
  std::filesystem::create_directories(path("inside/m"));
  write_triangle("inside/m/t.obj", 1);
  write_text(path("inside/s.xml"), R"(<scene version="3.0.0"><path value="m"/>
<shape type="obj"><string name="filename" value="t.obj"/></shape>
<shape type="obj">
<string name="filename" value="../../x.obj"/></shape></scene>)");
  try {
    load_scene(path("inside/s.xml"), {}, root);
    ADD_FAILURE() << "a mesh outside root was accepted";
  } catch (const UserError& err) {
    EXPECT_NE(std::string(err.what()).find("s.xml:4: "), std::string::npos) << err.what();
  }
}

TEST_F(Mitsuba3XmlTest, IncludedFilesKeepTheIncludersDialectAndMayHoldOneObject) {
  // A versionless included scene of a Mitsuba 3 file is Mitsuba 3 (snake_case read as written);
  // an included file may also be a single object.
  write_text(path("part.xml"), R"(<scene><shape type="sphere"><boolean name="flip_normals" value="true"/></shape></scene>)");
  write_text(path("ball.xml"), R"(<shape type="sphere"><float name="radius" value=" 2 "/>
    <integer name="unused_count" value=" +3 "/></shape>)");
  write_text(path("s.xml"), R"(<scene version="3.0.0"><include filename="part.xml"/>
    <include filename="ball.xml"/></scene>)");
  Scene scene = load_scene(path("s.xml"));
  ASSERT_EQ(scene.shapes.size(), 2u);
  EXPECT_TRUE(scene.shapes[0].flip_normals);
  EXPECT_FLOAT_EQ(std::get<Sphere>(scene.shapes[1].geometry).radius, 2);
  // 0.6 includers keep reading versionless files as 0.6 (camelCase translated).
  write_text(path("part.xml"), R"(<scene><shape type="sphere"><boolean name="flipNormals" value="true"/></shape></scene>)");
  write_text(path("s.xml"), R"(<scene version="0.6.0"><include filename="part.xml"/></scene>)");
  EXPECT_TRUE(load_scene(path("s.xml")).shapes[0].flip_normals);
  // A single object as the scene file itself is refused.
  EXPECT_NE(error_of(R"(<shape type="sphere"/>)").find("the root element is not <scene>"),
            std::string::npos);
}

TEST_F(Mitsuba3XmlTest, AliasesAndDuplicateIds) {
  const char* body = R"(<scene version="3.0.0">
  <bsdf type="diffuse" id="red"><rgb name="reflectance" value="0.8, 0.1, 0.1"/></bsdf>
  <alias id="red" as="paint"/>
  <shape type="sphere"><ref id="paint" name="bsdf"/></shape>
</scene>)";
  write_text(path("s.xml"), body);
  Scene scene = load_scene(path("s.xml"));
  const auto& diffuse = std::get<DiffuseBsdf>(scene.bsdfs[scene.shapes[0].bsdf].model);
  EXPECT_FLOAT_EQ(std::get<ConstantTexture>(diffuse.reflectance).value.x, 0.8f);
  std::string e = error_of(R"(<scene version="3.0.0">
  <bsdf type="diffuse" id="a"/>
  <bsdf type="diffuse" id="a"/>
</scene>)");
  EXPECT_NE(e.find("s.xml:3: id 'a' is used twice (first at"), std::string::npos) << e;
  e = error_of("<scene version=\"3.0.0\">\n<alias id=\"nothing\" as=\"b\"/></scene>");
  EXPECT_NE(e.find("s.xml:2: "), std::string::npos) << e;
}

TEST_F(Mitsuba3XmlTest, ValueFormsOfPointsVectorsAndTransforms) {
  write_text(path("s.xml"), R"(<scene version="3.0.0">
  <shape type="sphere"><point name="center" value="1, 2, 3"/></shape>
  <shape type="sphere"><transform name="to_world">
    <scale value="2"/><rotate value="0, 0, 1" angle="90"/><translate value="1 0 0"/>
  </transform><boolean name="flip_normals" value="True"/></shape>
  <shape type="sphere"><transform name="to_world">
    <matrix value="2 0 0  0 2 0  0 0 2"/></transform><point name="center" value="1"/></shape>
  <shape type="sphere"><transform name="to_world">
    <matrix value="1 0 0 5  0 1 0 6  0 0 1 7  0 0 0 1"/></transform></shape>
</scene>)");
  Scene scene = load_scene(path("s.xml"));
  ASSERT_EQ(scene.shapes.size(), 4u);
  auto sphere = [&](int i) { return std::get<Sphere>(scene.shapes[i].geometry); };
  EXPECT_EQ(sphere(0).center, V3f(1, 2, 3));
  // scale 2, then rotate +x onto +y, then translate by +x: the origin lands on (1, 0, 0).
  EXPECT_NEAR(sphere(1).center.x, 1, 1e-6);
  EXPECT_NEAR(sphere(1).radius, 2, 1e-6);
  EXPECT_TRUE(scene.shapes[1].flip_normals);
  // A 3x3 matrix is the linear part only: (1,1,1) scaled by 2.
  EXPECT_NEAR(sphere(2).center.x, 2, 1e-6);
  EXPECT_NEAR(sphere(2).radius, 2, 1e-6);
  EXPECT_EQ(sphere(3).center, V3f(5, 6, 7));
  // 9 numbers in a 0.6 file, and 5 anywhere, are refused with the line.
  std::string e = error_of(
      "<scene>\n<shape type=\"sphere\"><transform name=\"toWorld\">\n<matrix value=\"1 0 0 0 1 0 0 "
      "0 1\"/></transform></shape></scene>");
  EXPECT_NE(e.find("s.xml:3: <matrix> has 9 numbers, not 16"), std::string::npos) << e;
}

TEST_F(Mitsuba3XmlTest, LookatWithoutUpTakesAPerpendicular) {
  for (const char* target : {"0, 0, 1", "0, 1, 0", "1, 2, -3", "0, 0, -1"}) {
    write_text(path("s.xml"), fmt::format(R"(<scene version="3.0.0"><sensor type="perspective">
  <transform name="to_world"><lookat origin="1, 1, 1" target="{}"/></transform>
</sensor></scene>)", target));
    Scene scene = load_scene(path("s.xml"));
    const M44f& m = scene.camera.to_world;
    const V3f x(m[0][0], m[0][1], m[0][2]), y(m[1][0], m[1][1], m[1][2]), z(m[2][0], m[2][1], m[2][2]);
    auto values = parse_numbers(target, Location{});
    const V3f dir = normalize(V3f(float(values[0]), float(values[1]), float(values[2])) - V3f(1));
    EXPECT_NEAR((z - dir).length(), 0, 1e-5) << target;
    EXPECT_NEAR(x.length(), 1, 1e-5) << target;
    EXPECT_NEAR(x.dot(z), 0, 1e-5) << target;
    EXPECT_NEAR(y.dot(z), 0, 1e-5) << target;
    EXPECT_NEAR((x.cross(y) - z).length(), 0, 1e-5) << target;  // right-handed
  }
}

TEST_F(Mitsuba3XmlTest, SpectrumFilesAndUnsupportedSpectra) {
  // A constant 0.4 over the whole visible range: Mitsuba 3 reads it as 0.4 times the
  // equal-energy white (X = Y = Z = 1) in linear sRGB, no white balance; a 0.6 file as grey.
  write_text(path("flat.spd"), "# a flat spectrum\n360 0.4\n500 0.4\n\n600 0.4  # comment\n830 0.4\n");
  const Color equal_energy(3.2404542f - 1.5371385f - 0.4985314f, -0.9692660f + 1.8760108f + 0.0415560f,
                           0.0556434f - 0.2040259f + 1.0572252f);
  auto reflectance_in = [&](const std::string& version, const std::string& spectrum) {
    write_text(path("s.xml"), fmt::format(R"(<scene version="{}"><shape type="sphere"><bsdf type="diffuse">
    <spectrum name="reflectance" {}/></bsdf></shape></scene>)", version, spectrum));
    Scene scene = load_scene(path("s.xml"));
    EXPECT_TRUE(warnings(scene).empty()) << warnings(scene)[0];
    return std::get<ConstantTexture>(std::get<DiffuseBsdf>(scene.bsdfs[0].model).reflectance).value;
  };
  for (const char* spectrum : {R"(filename="flat.spd")", R"(value="360:0.4 830:0.4")",
                               R"(value="360:0.4, 600:0.4,830:0.4")"}) {
    const Color c = reflectance_in("3.0.0", spectrum);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], 0.4f * equal_energy[k], 0.01f) << spectrum << k;
    const Color grey = reflectance_in("0.6.0", spectrum);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(grey[k], 0.4f, 0.01f) << spectrum << k;
  }
  // Out of gamut: clamped to [0, 1] for a reflectance, with a warning naming the line.
  write_text(path("s.xml"), R"(<scene version="3.0.0"><shape type="sphere"><bsdf type="diffuse">
    <spectrum name="reflectance" value="360:0.9, 830:0.9"/></bsdf></shape></scene>)");
  Scene scene = load_scene(path("s.xml"));
  ASSERT_EQ(warnings(scene).size(), 1u);
  EXPECT_NE(warnings(scene)[0].find("s.xml:2: spectrum outside the sRGB gamut clamped"), std::string::npos);
  EXPECT_FLOAT_EQ(
      std::get<ConstantTexture>(std::get<DiffuseBsdf>(scene.bsdfs[0].model).reflectance).value.x, 1);
  write_text(path("bad.spd"), "400 0.4\n300 0.4\n");
  std::string e = error_of(R"(<scene version="3.0.0"><shape type="sphere"><bsdf type="diffuse">
    <spectrum name="reflectance" filename="bad.spd"/></bsdf></shape></scene>)");
  EXPECT_NE(e.find("bad.spd:2: spectrum wavelengths must increase"), std::string::npos) << e;
  e = error_of(R"(<scene version="3.0.0"><shape type="sphere"><emitter type="area">
    <spectrum type="blackbody" name="radiance"><float name="temperature" value="3000"/></spectrum>
    </emitter></shape></scene>)");
  EXPECT_NE(e.find("s.xml:2: spectrum plugins"), std::string::npos) << e;
}

TEST_F(Mitsuba3XmlTest, UnknownElementsAreErrorsInMitsuba3Files) {
  std::string e = error_of("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n<colour "
                           "name=\"x\" value=\"1\"/></shape></scene>");
  EXPECT_NE(e.find("s.xml:3: unknown element <colour>"), std::string::npos) << e;
  e = error_of("<scene version=\"3.0.0\">\n\n<thing/></scene>");
  EXPECT_NE(e.find("s.xml:3: unknown element <thing>"), std::string::npos) << e;
  e = error_of("<scene version=\"3.0.0\">\n<shape type=\"sphere\">\n<include filename=\"x.xml\"/>"
               "</shape></scene>");
  EXPECT_NE(e.find("s.xml:3: <include> inside an object"), std::string::npos) << e;
  // 0.6 files keep today's reading: a warning.
  write_text(path("s.xml"), "<scene version=\"0.6.0\">\n\n<thing/></scene>");
  Scene scene = load_scene(path("s.xml"));
  ASSERT_EQ(warnings(scene).size(), 1u);
  EXPECT_NE(warnings(scene)[0].find("s.xml:3: unknown element <thing> ignored"), std::string::npos);
}

// A camera at the origin looking down +z at an emitting plane z = 5 that fills the view.
std::string clip_scene(const std::string& sensor_extra, const std::string& film_extra = {}) {
  return fmt::format(R"(<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="90"/>{}
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/>{}</film>
  </sensor>
  <shape type="rectangle"><transform name="to_world"><scale value="100"/>
      <rotate value="1, 0, 0" angle="180"/><translate value="0, 0, 5"/></transform>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
</scene>)", sensor_extra, film_extra);
}

int lit_pixels(const Scene& scene) {
  RenderSettings settings;
  settings.spp = 1;
  const Image image = render_scene(scene, settings).image;
  int lit = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) lit += image.at(x, y, 0) > 0;
  return lit;
}

TEST_F(Mitsuba3XmlTest, ClipPlanesAreDistancesAlongTheViewAxis) {
  // The corners see the plane 5 sqrt(3) away along their rays, but 5 along the view axis.
  auto scene_with = [&](const std::string& clips) {
    write_text(path("s.xml"), clip_scene(clips));
    return load_scene(path("s.xml"));
  };
  EXPECT_EQ(lit_pixels(scene_with(R"(<float name="far_clip" value="5.01"/>)")), 32 * 32);
  EXPECT_EQ(lit_pixels(scene_with(R"(<float name="far_clip" value="4.99"/>)")), 0);
  EXPECT_EQ(lit_pixels(scene_with(R"(<float name="near_clip" value="5.01"/>)")), 0);
  EXPECT_EQ(lit_pixels(scene_with(R"(<float name="near_clip" value="4.99"/>)")), 32 * 32);
  // Mitsuba 3's defaults in a Mitsuba 3 file; a 0.6 file asks for none.
  Scene scene = scene_with("");
  EXPECT_FLOAT_EQ(scene.camera.near_clip, 0.01f);
  EXPECT_FLOAT_EQ(scene.camera.far_clip, 1e4f);
  EXPECT_NE(error_of(clip_scene(R"(<float name="near_clip" value="2"/><float name="far_clip" value="1"/>)"))
                .find("s.xml:2: near_clip 2 and far_clip 1"),
            std::string::npos);
}

TEST_F(Mitsuba3XmlTest, FocalLengthAndPrincipalPoint) {
  // 50mm on 36 x 24 mm film along the diagonal; the film's own aspect decides the x extent.
  for (const char* focal : {R"(<string name="focal_length" value="28mm"/>)",
                            R"(<float name="focal_length" value="28"/>)"}) {
    std::string text = clip_scene("");
    text.replace(text.find(R"(<float name="fov" value="90"/>)"), 30, focal);
    write_text(path("s.xml"), text);
    Scene scene = load_scene(path("s.xml"));
    const double half_diagonal = std::sqrt(36.0 * 36 + 24 * 24) / (2 * 28);
    EXPECT_NEAR(scene.camera.tan_half_x, half_diagonal / std::sqrt(2), 1e-6) << focal;
    EXPECT_NEAR(scene.camera.tan_half_y, half_diagonal / std::sqrt(2), 1e-6) << focal;
  }
  std::string e = error_of(clip_scene(R"(<string name="focal_length" value="50mm"/>)"));
  EXPECT_NE(e.find("s.xml:2: give 'fov' or 'focal_length', not both"), std::string::npos) << e;
  // The offset moves what the film shows: a light at the centre appears a quarter to the left.
  const std::string spot = R"(<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/>{}
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/></film>
  </sensor>
  <shape type="sphere"><point name="center" value="0, 0, 10"/><float name="radius" value="0.3"/>
    <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
</scene>)";
  auto centroid_x = [&](const std::string& offset) {
    write_text(path("s.xml"), fmt::format(fmt::runtime(spot), offset));
    RenderSettings settings;
    settings.spp = 4;
    const Image image = render_scene(load_scene(path("s.xml")), settings).image;
    double sum = 0, weighted = 0;
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        sum += image.at(x, y, 0);
        weighted += (x + 0.5) * image.at(x, y, 0);
      }
    return weighted / sum;
  };
  EXPECT_NEAR(centroid_x(""), 16, 0.5);
  EXPECT_NEAR(centroid_x(R"(<float name="principal_point_offset_x" value="0.25"/>)"), 8, 0.5);
}

TEST_F(Mitsuba3XmlTest, FilmFormatsOutsideOurOutputAreWarnings) {
  write_text(path("s.xml"), clip_scene("", R"(
    <string name="pixel_format" value="rgb"/><string name="component_format" value="float32"/>
    <string name="file_format" value="openexr"/><rfilter type="box"/>)"));
  Scene scene = load_scene(path("s.xml"));
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings[0];
  write_text(path("s.xml"), clip_scene("", R"(
    <string name="pixel_format" value="rgba"/>
    <string name="component_format" value="float16"/>
    <rfilter type="gaussian"><float name="stddev" value="0.3"/></rfilter>)"));
  scene = load_scene(path("s.xml"));
  std::string all;
  for (const std::string& w : scene.warnings) all += w + "\n";
  EXPECT_NE(all.find("s.xml:4: film pixel_format 'rgba' not supported; written as RGB without alpha"),
            std::string::npos) << all;
  EXPECT_NE(all.find("s.xml:5: film component_format 'float16' not supported; written as float32"),
            std::string::npos) << all;
  EXPECT_EQ(scene.warnings.size(), 2u) << all;  // the gaussian filter is read as it is
  EXPECT_FLOAT_EQ(scene.filter.stddev, 0.3f);
}

}  // namespace
}  // namespace darkroom::testing
