// The top level of a scene file: sensor (camera, film, sampler), integrator, free-standing
// BSDFs / textures, shapes, emitters and torrey's <background>.
#include "renderer/scene/scene_parser.h"

#include <cmath>
#include <set>

#include "common/error.h"
#include "renderer/scene/scene_builder.h"

namespace darkroom {

namespace {

void warn(Scene& scene, const Location& where, const std::string& text) {
  scene.warnings.push_back(fmt::format("{}: {}", where.str(), text));
}

void build_sensor(Scene& scene, SceneObject& s) {
  if (s.type != "perspective" && s.type != "thinlens")
    fail_at(s.where, fmt::format("sensor '{}' is not supported (perspective)", s.type));
  if (s.type == "thinlens") {
    warn(scene, s.where, "sensor 'thinlens' rendered as 'perspective' (no depth of field)");
    for (const char* n : {"aperture_radius", "focus_distance"})
      if (Property* p = s.find(n)) p->used = true;
  }
  Camera& camera = scene.camera;
  camera.to_world = s.get_transform("to_world", M44f());
  if (s.has("focal_length")) fail_at(s.where, "focalLength is not supported; give 'fov' in degrees");
  // Without fov Mitsuba assumes a 50 mm lens on 35 mm film: 2 atan(18 / 50) = 39.6 deg along x.
  if (!s.has("fov"))
    warn(scene, s.where, "no 'fov': used 39.6 degrees (a 50 mm lens on 36 mm film)");
  double fov = s.get_float("fov", 2 * std::atan(18.0 / 50.0) * 180 / kPi);
  if (!(fov > 0 && fov < 180))
    fail_at(s.where, fmt::format("fov {} is not in (0, 180) degrees", fov));
  std::string axis = s.get_string("fov_axis", "x");
  for (const char* n : {"near_clip", "far_clip", "shutter_open", "shutter_close"})
    if (Property* p = s.find(n)) {
      p->used = true;
      warn(scene, p->where, fmt::format("sensor '{}' not supported; ignored", n));
    }

  camera.width = 768;  // Mitsuba's hdrfilm defaults
  camera.height = 576;
  auto films = s.children_with("film");
  if (films.size() > 1) fail_at(s.where, "a sensor takes one <film>");
  if (!films.empty()) {
    SceneObject& f = *films[0];
    if (f.type != "hdrfilm")
      warn(scene, f.where,
           fmt::format("film '{}' treated as 'hdrfilm' (float EXR output)", f.type));
    // Checked as read (int64): a width of 2^32 + 1 must not become 1 in an int.
    const std::int64_t width = f.get_integer("width", 768), height = f.get_integer("height", 576);
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
      fail_at(f.where, fmt::format("film size {}x{} is not valid (1 to 16384 pixels a side)", width, height));
    camera.width = int(width);
    camera.height = int(height);
    // Output-format settings: the EXR we write is decided by render's -o.
    for (const char* n : {"file_format", "pixel_format", "component_format", "banner",
                          "high_quality_edges", "attach_log"})
      if (Property* p = f.find(n)) p->used = true;
    if (f.has("crop_offset_x") || f.has("crop_width"))
      warn(scene, f.where, "film crop ignored; use render --crop");
    for (auto& rf : f.children_with("rfilter")) {
      if (rf->type != "box")
        warn(scene, rf->where, fmt::format("rfilter '{}' not supported; used box", rf->type));
      for (Property& p : rf->properties) p.used = true;
    }
    f.report_unused(scene.warnings);
  }
  double aspect = double(camera.width) / camera.height;
  double t = std::tan(fov * kPi / 360);
  if (axis == "smaller") axis = aspect > 1 ? "y" : "x";
  if (axis == "larger") axis = aspect > 1 ? "x" : "y";
  if (axis == "x") {
    camera.tan_half_x = float(t);
    camera.tan_half_y = float(t / aspect);
  } else if (axis == "y") {
    camera.tan_half_y = float(t);
    camera.tan_half_x = float(t * aspect);
  } else if (axis == "diagonal") {
    double diagonal = std::sqrt(aspect * aspect + 1);
    camera.tan_half_x = float(t * aspect / diagonal);
    camera.tan_half_y = float(t / diagonal);
  } else {
    fail_at(s.where, fmt::format("fovAxis '{}' is not x, y, diagonal, smaller or larger", axis));
  }

  for (auto& sampler : s.children_with("sampler")) {
    if (sampler->type != "independent")
      warn(scene, sampler->where,
           fmt::format("sampler '{}' replaced by independent random samples", sampler->type));
    scene.sample_count = sampler->get_integer("sample_count", 4);
    if (scene.sample_count <= 0) fail_at(sampler->where, "sampleCount must be positive");
    for (Property& p : sampler->properties)
      if (!p.used && sampler->type != "independent") p.used = true;  // e.g. scramble, dimension
    sampler->report_unused(scene.warnings);
  }
  for (const ObjectChild& c : s.children)
    if (c.object->tag != "film" && c.object->tag != "sampler")
      warn(scene, c.object->where, fmt::format("<{}> inside a sensor ignored", c.object->tag));
  s.report_unused(scene.warnings);
}

// A sample count of the direct integrator: an <integer> from 0 to 2^20.
int sample_count_of(SceneObject& i, const char* name, std::int64_t fallback) {
  const std::int64_t n = i.get_integer(name, fallback);
  if (n < 0 || n > (1 << 20))
    fail_at(i.find(name)->where, fmt::format("{} {} is not in 0 to 2^20", name, n));
  return int(n);
}

void build_integrator(Scene& scene, SceneObject& i) {
  IntegratorSettings& settings = scene.integrator;
  if (i.type == "moment") {
    // Mitsuba's wrapper that adds the second moment to its output: our EXRs always carry it
    // (the moment2 channels), so the wrapped integrator is all there is to read.
    auto inner = i.children_with("integrator");
    if (inner.size() != 1)
      fail_at(i.where, "integrator 'moment' needs exactly one nested <integrator>");
    i.report_unused(scene.warnings);
    build_integrator(scene, *inner[0]);
    return;
  }
  if (i.type == "direct") {
    settings.type = IntegratorSettings::Type::Direct;
    if (i.has("shading_samples") && (i.has("emitter_samples") || i.has("bsdf_samples")))
      fail_at(i.where, "give 'shading_samples' or 'emitter_samples'/'bsdf_samples', not both");
    const int shading = sample_count_of(i, "shading_samples", 1);
    settings.emitter_samples = sample_count_of(i, "emitter_samples", shading);
    settings.bsdf_samples = sample_count_of(i, "bsdf_samples", shading);
    if (settings.emitter_samples + settings.bsdf_samples == 0)
      fail_at(i.where, "integrator 'direct' needs at least one emitter or BSDF sample");
    settings.hide_emitters = i.get_boolean("hide_emitters", false);
    scene.max_depth = 2;  // what the output records: emitters and direct light
    i.report_unused(scene.warnings);
    return;
  }
  // Without participating media these estimate what `path` does (the same expectation).
  static const std::set<std::string> path_like = {
      "volpath", "volpath_simple", "volpathmis", "bdpt", "pssmlt", "mlt", "erpt", "ptracer",
      "prb", "prb_basic", "prbvolpath"};
  if (i.type != "path") {
    if (!path_like.count(i.type))
      fail_at(i.where, fmt::format("integrator '{}' is not supported (path, direct, moment; "
                                   "volpath, bdpt, mlt and others of path's expectation are "
                                   "rendered as path)", i.type));
    warn(scene, i.where,
         fmt::format("integrator '{}' rendered by unidirectional path tracing (same expectation)",
                     i.type));
  }
  scene.max_depth = int(i.get_integer("max_depth", -1));
  if (scene.max_depth < -1 || scene.max_depth == 0)
    fail_at(i.where, "max_depth must be -1 or positive");
  const std::int64_t rr_depth = i.get_integer("rr_depth", 5);
  if (rr_depth < 1 || rr_depth > 1000000)
    fail_at(i.where, fmt::format("rr_depth {} is not in 1 to 10^6", rr_depth));
  settings.rr_depth = int(rr_depth);
  settings.hide_emitters = i.get_boolean("hide_emitters", false);
  // Mitsuba's strict_normals: no light leaks where shading and geometric normals disagree on
  // a side; our BSDFs are evaluated in the shading frame, so it is a warning when asked for.
  if (Property* p = i.find("strict_normals")) {
    if (i.get_boolean("strict_normals", false))
      warn(scene, p->where, "strict_normals not supported; shading normals are used as they are");
  }
  if (i.type == "path")
    i.report_unused(scene.warnings);
  else
    for (Property& p : i.properties) p.used = true;
}

std::string hash_scene(const std::vector<std::string>& files,
                       const std::map<std::string, std::string>& defines) {
  std::uint64_t h = fnv1a64(nullptr, 0);
  std::vector<char> buffer(1 << 16);
  for (const std::string& path : files) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) fail("{}: cannot read to hash the scene", path);
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), f)) > 0)
      h = fnv1a64(buffer.data(), n, h);
    std::fclose(f);
    h = fnv1a64("\0", 1, h);  // a separator, so moving bytes between files changes the hash
  }
  for (const auto& [name, value] :
       defines) {  // std::map: sorted, so the order of -D does not matter
    std::string item = name + "=" + value + "\n";
    h = fnv1a64(item.data(), item.size(), h);
  }
  return fmt::format("{:016x}", h);
}

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 0x100000001b3ull;
  }
  return hash;
}

Scene load_scene(const std::string& path, const std::map<std::string, std::string>& defines,
                 const std::string& root) {
  XmlScene xml = read_scene_xml(path, defines, root);
  Scene scene;
  scene.warnings = xml.warnings;
  BuildContext ctx{scene, root, {}, {}, {}, xml.scene_file, xml.search_folders};
  bool have_sensor = false, have_background = false;
  for (auto& object : xml.objects) {
    const std::string& tag = object->tag;
    if (tag == "sensor") {
      if (have_sensor) fail_at(object->where, "a second <sensor>; only one camera is supported");
      have_sensor = true;
      build_sensor(scene, *object);
    } else if (tag == "integrator") {
      build_integrator(scene, *object);
    } else if (tag == "shape") {
      build_shape(ctx, *object);
    } else if (tag == "bsdf") {
      if (object->id.empty())
        warn(scene, object->where, "a top-level <bsdf> without id is never used");
      build_bsdf(ctx, *object);  // checked now, so errors point at its definition
    } else if (tag == "texture") {
      if (object->id.empty())
        warn(scene, object->where, "a top-level <texture> without id is never used");
    } else if (tag == "emitter") {
      if (object->type == "constant") {
        if (have_background) warn(scene, object->where, "a second background replaces the first");
        have_background = true;
      }
      build_emitter(ctx, *object);
    } else if (tag == "background") {
      // torrey's extension: the radiance of rays that leave the scene.
      if (have_background) warn(scene, object->where, "a second background replaces the first");
      have_background = true;
      scene.background = object->get_color("radiance", Color(0));
      object->report_unused(scene.warnings);
    } else {
      fail_at(object->where, fmt::format("<{}> is not supported at the top level", tag));
    }
  }
  if (!have_sensor)
    warn(scene, Location{path, 1}, "no <sensor>: a default camera at the origin looking down +z");
  std::vector<std::string> files = xml.files;
  files.insert(files.end(), ctx.referenced_files.begin(), ctx.referenced_files.end());
  scene.hash = hash_scene(files, defines);
  return scene;
}

}  // namespace darkroom
