// The top level of a scene file: sensor (camera, film, sampler), integrator, free-standing
// BSDFs / textures, shapes, emitters and torrey's <background>.
#include "renderer/scene/scene_parser.h"

#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>

#include "common/error.h"
#include "renderer/scene/scene_builder.h"

namespace darkroom {

namespace {

void warn(Scene& scene, const Location& where, const std::string& text) {
  scene.warnings.push_back(fmt::format("{}: {}", where.str(), text));
}

// Mitsuba's focal_length: a <float> or a <string> "<x>mm" (or "<x>"), default 50 mm.
double focal_length_mm(SceneObject& s) {
  Property* p = s.find("focal_length");
  if (!p) return 50;
  double value = 0;
  if (std::holds_alternative<std::string>(p->value)) {
    std::string text = s.get_string("focal_length", "");
    if (text.size() > 2 && text.compare(text.size() - 2, 2, "mm") == 0)
      text.resize(text.size() - 2);
    auto v = parse_numbers(text, p->where);
    if (v.size() != 1) fail_at(p->where, fmt::format("focal_length '{}' is not <x>mm", text));
    value = v[0];
  } else {
    value = s.get_float("focal_length", 50);
  }
  if (!(value > 0)) fail_at(p->where, fmt::format("focal_length {} must be positive", value));
  return value;
}

// Mitsuba's <rfilter> (pixel_filter.h), with its parameters as each version names them: 0.6's
// box has a radius (3's is 1/2), 3's tent has one (0.6's is 1); mitchell's B and C.
PixelFilter read_rfilter(SceneObject& rf, std::vector<std::string>& warnings) {
  PixelFilter filter;
  const std::string& type = rf.type;
  if (type == "box") {
    filter.type = PixelFilter::Type::Box;
    filter.radius = rf.mitsuba3 ? 0.5f : float(rf.get_float("radius", 0.5));
  } else if (type == "tent") {
    filter.type = PixelFilter::Type::Tent;
    filter.radius = rf.mitsuba3 ? float(rf.get_float("radius", 1)) : 1.0f;
  } else if (type == "gaussian") {
    filter.type = PixelFilter::Type::Gaussian;
    filter.stddev = float(rf.get_float("stddev", 0.5));
    if (!(filter.stddev > 0) || filter.stddev > 16)
      fail_at(rf.where, fmt::format("gaussian stddev {} is not in (0, 16] pixels", filter.stddev));
  } else if (type == "mitchell") {
    filter.type = PixelFilter::Type::Mitchell;
    filter.b = float(rf.get_float(rf.mitsuba3 ? "B" : "b", 1.0 / 3));
    filter.c = float(rf.get_float(rf.mitsuba3 ? "C" : "c", 1.0 / 3));
  } else if (type == "catmullrom") {
    filter.type = PixelFilter::Type::CatmullRom;
  } else if (type == "lanczos") {
    filter.type = PixelFilter::Type::Lanczos;
    const std::int64_t lobes = rf.get_integer("lobes", 3);
    if (lobes < 1 || lobes > 16) fail_at(rf.where, fmt::format("lanczos lobes {} is not in 1 to 16", lobes));
    filter.radius = float(lobes);
  } else {
    fail_at(rf.where, fmt::format("rfilter '{}' is not supported (box, tent, gaussian, mitchell, "
                                  "catmullrom, lanczos)", type));
  }
  if (!(filter.radius > 0) || filter.radius > 16)
    fail_at(rf.where, fmt::format("rfilter radius {} is not in (0, 16] pixels", filter.radius));
  rf.report_unused(warnings);
  return make_pixel_filter(filter);
}

// Mitsuba's hdrfilm. We always write float32 RGB (plus the moment2 channels) to render's -o:
// what the film asks for otherwise is a warning naming its line.
void build_film(Scene& scene, SceneObject& f) {
  Camera& camera = scene.camera;
  if (f.type != "hdrfilm")
    warn(scene, f.where, fmt::format("film '{}' treated as 'hdrfilm' (float EXR output)", f.type));
  // Checked as read (int64): a width of 2^32 + 1 must not become 1 in an int.
  const std::int64_t width = f.get_integer("width", 768), height = f.get_integer("height", 576);
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    fail_at(f.where, fmt::format("film size {}x{} is not valid (1 to 16384 pixels a side)", width, height));
  camera.width = int(width);
  camera.height = int(height);
  auto expect = [&](const char* name, std::initializer_list<const char*> faithful,
                    const char* written) {
    Property* p = f.find(name);
    if (!p) return;
    const std::string value = f.get_string(name, "");
    for (const char* ok : faithful)
      if (value == ok) return;
    warn(scene, p->where, fmt::format("film {} '{}' not supported; written as {}", name, value, written));
  };
  expect("file_format", {"openexr", "exr"}, "OpenEXR");
  expect("pixel_format", {"rgb"}, "RGB without alpha");
  expect("component_format", {"float32"}, "float32");
  // Settings that change nothing in our output: banners and logs (0.6), Kahan summation, the
  // film border splatting needs (filter importance sampling has none).
  for (const char* n : {"banner", "high_quality_edges", "attach_log", "compensate", "sample_border"})
    if (Property* p = f.find(n)) p->used = true;
  if (f.has("crop_offset_x") || f.has("crop_offset_y") || f.has("crop_width") ||
      f.has("crop_height")) {
    warn(scene, f.where, "film crop ignored; use render --crop");
    for (const char* n : {"crop_offset_x", "crop_offset_y", "crop_width", "crop_height"})
      if (Property* p = f.find(n)) p->used = true;
  }
  auto filters = f.children_with("rfilter");
  if (filters.size() > 1) fail_at(f.where, "a film takes one <rfilter>");
  if (!filters.empty()) scene.filter = read_rfilter(*filters[0], scene.warnings);
  f.report_unused(scene.warnings);
}

}  // namespace

FieldOfView read_fov(SceneObject& s) {
  if (s.has("fov") && s.has("focal_length"))
    fail_at(s.where, "give 'fov' or 'focal_length', not both");
  FieldOfView fov;
  if (s.has("fov")) {
    fov.degrees = s.get_float("fov", 0);
    fov.axis = s.get_string("fov_axis", "x");
  } else {
    const double focal = focal_length_mm(s);
    fov.degrees = 2 * std::atan(std::sqrt(36.0 * 36.0 + 24.0 * 24.0) / (2 * focal)) * 180 / kPi;
    fov.axis = "diagonal";
    if (Property* p = s.find("fov_axis")) p->used = true;  // Mitsuba ignores it here too
  }
  if (!(fov.degrees > 0 && fov.degrees < 180))
    fail_at(s.where, fmt::format("fov {} is not in (0, 180) degrees", fov.degrees));
  return fov;
}

// tan(half the field of view) along x and y for a film of this aspect (width / height).
void fov_tangents(const SceneObject& s, FieldOfView fov, double aspect, float& tan_half_x,
                  float& tan_half_y) {
  double t = std::tan(fov.degrees * kPi / 360);
  std::string& axis = fov.axis;
  if (axis == "smaller") axis = aspect > 1 ? "y" : "x";
  if (axis == "larger") axis = aspect > 1 ? "x" : "y";
  if (axis == "x") {
    tan_half_x = float(t);
    tan_half_y = float(t / aspect);
  } else if (axis == "y") {
    tan_half_y = float(t);
    tan_half_x = float(t * aspect);
  } else if (axis == "diagonal") {
    double diagonal = std::sqrt(aspect * aspect + 1);
    tan_half_x = float(t * aspect / diagonal);
    tan_half_y = float(t / diagonal);
  } else {
    fail_at(s.where, fmt::format("fov_axis '{}' is not x, y, diagonal, smaller or larger", axis));
  }
}

namespace {

void build_sensor(Scene& scene, SceneObject& s) {
  if (s.type != "perspective" && s.type != "thinlens" && s.type != "orthographic")
    fail_at(s.where, fmt::format("sensor '{}' is not supported (perspective, orthographic)", s.type));
  if (s.type == "thinlens") {
    warn(scene, s.where, "sensor 'thinlens' rendered as 'perspective' (no depth of field)");
    for (const char* n : {"aperture_radius", "focus_distance"})
      if (Property* p = s.find(n)) p->used = true;
  }
  Camera& camera = scene.camera;
  const bool orthographic = s.type == "orthographic";
  if (orthographic) camera.projection = Camera::Projection::Orthographic;
  camera.to_world = s.get_transform("to_world", M44f());
  std::optional<FieldOfView> fov;
  if (!orthographic) fov = read_fov(s);
  // Clip planes: distances along the view axis, so a ray's are clip / cos(angle to the axis).
  // Mitsuba 3's defaults in its files; 0.6 files are read as they always were (no clipping)
  // unless they ask.
  camera.near_clip = float(s.get_float("near_clip", s.mitsuba3 ? 1e-2 : 0));
  camera.far_clip = float(s.get_float("far_clip", s.mitsuba3 ? 1e4 : kInfinity));
  if (!(camera.near_clip >= 0 && camera.far_clip > camera.near_clip))
    fail_at(s.where, fmt::format("near_clip {} and far_clip {} are not 0 <= near < far",
                                 camera.near_clip, camera.far_clip));
  // In units of the film's width and height, added to the film position (Mitsuba 3's
  // perspective camera; its orthographic one has none).
  if (!orthographic)
    camera.principal_point_offset = V2f(float(s.get_float("principal_point_offset_x", 0)),
                                        float(s.get_float("principal_point_offset_y", 0)));
  // No animated transforms here: the shutter interval changes nothing.
  for (const char* n : {"shutter_open", "shutter_close"})
    if (Property* p = s.find(n)) p->used = true;

  camera.width = 768;  // Mitsuba's hdrfilm defaults
  camera.height = 576;
  // Without an <rfilter>, Mitsuba's (0.6 and 3) gaussian of stddev 1/2; torrey's pixels are
  // sampled uniformly: a box.
  PixelFilter default_filter;
  if (!s.torrey) default_filter.type = PixelFilter::Type::Gaussian;
  scene.filter = make_pixel_filter(default_filter);
  auto films = s.children_with("film");
  if (films.size() > 1) fail_at(s.where, "a sensor takes one <film>");
  if (!films.empty()) build_film(scene, *films[0]);
  if (fov)
    fov_tangents(s, *fov, double(camera.width) / camera.height, camera.tan_half_x,
                 camera.tan_half_y);

  for (auto& sampler : s.children_with("sampler")) {
    // independent is ours exactly, and so is sobol (Mitsuba 0.6 had a scrambled Sobol sampler;
    // ours is Owen-scrambled Sobol: the same sequence, another scramble). Every other stratified
    // or low-discrepancy sampler of Mitsuba 0.6 and 3 becomes our Sobol points
    // (renderer/sampler.h): the same purpose, other points, so a warning. Their own parameters
    // (scramble, dimension, jitter...) mean nothing to ours and are reported unused.
    static const char* const kStratified[] = {"stratified", "multijitter", "orthogonal", "ldsampler",
                                              "halton",     "hammersley"};
    if (sampler->type == "independent") {
      scene.sampler = SamplerKind::Independent;
    } else if (sampler->type == "sobol") {
      scene.sampler = SamplerKind::Sobol;
    } else if (std::find(std::begin(kStratified), std::end(kStratified), sampler->type) !=
               std::end(kStratified)) {
      scene.sampler = SamplerKind::Sobol;
      warn(scene, sampler->where,
           fmt::format("sampler '{}' rendered with Owen-scrambled Sobol points", sampler->type));
    } else {
      fail_at(sampler->where, fmt::format("sampler '{}' is not supported (independent, stratified, "
                                          "multijitter, orthogonal, ldsampler, halton, hammersley, sobol)",
                                          sampler->type));
    }
    scene.sample_count = sampler->get_integer("sample_count", 4);
    if (scene.sample_count <= 0) fail_at(sampler->where, "sampleCount must be positive");
    sampler->report_unused(scene.warnings);
  }
  for (const ObjectChild& c : s.children) {
    if (c.object->tag != "film" && c.object->tag != "sampler")
      warn(scene, c.object->where, fmt::format("<{}> inside a sensor ignored", c.object->tag));
    c.looked_up = true;  // warned above, or built
  }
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

// XXH3-64 of every file the scene reads, in order, each followed by a 0 byte (so that moving
// bytes from one file to the next changes it), then of the -D values: FNV-1a, one byte at a
// time, took 93 ms of CPU on a 64 MB scene of 442 PLY meshes; XXH3 reads at memory speed.
std::string hash_scene(const std::vector<std::string>& files,
                       const std::map<std::string, std::string>& defines) {
  std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(),
                                                                 &XXH3_freeState);
  if (!state || XXH3_64bits_reset(state.get()) != XXH_OK) fail("cannot hash the scene");
  std::vector<char> buffer(1 << 20);
  for (const std::string& path : files) {
    std::unique_ptr<FILE, decltype(&std::fclose)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
    if (!f) fail("{}: cannot read to hash the scene", path);
    std::size_t n;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), f.get())) > 0)
      XXH3_64bits_update(state.get(), buffer.data(), n);
    XXH3_64bits_update(state.get(), "", 1);
  }
  for (const auto& [name, value] :
       defines) {  // std::map: sorted, so the order of -D does not matter
    std::string item = name + "=" + value + "\n";
    XXH3_64bits_update(state.get(), item.data(), item.size());
  }
  return fmt::format("{:016x}", XXH3_64bits_digest(state.get()));
}

}  // namespace

Scene load_scene(const std::string& path, const std::map<std::string, std::string>& defines,
                 const std::string& root, LegacyDialect dialect) {
  XmlScene xml = read_scene_xml(path, defines, root);
  Scene scene;
  scene.warnings = xml.warnings;
  BuildContext ctx{scene, root, {}, {}, {}, xml.scene_file, xml.search_folders, {}, {},
                   apply_legacy_dialect(xml, dialect), {}, {}};
  preload_mesh_files(ctx, xml.objects);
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
  // A dialect other than the rule's renders other models: another scene for exrmerge.
  std::map<std::string, std::string> hashed = defines;
  if (ctx.dialect.overridden) hashed["\n--dialect"] = ctx.dialect.torrey ? "torrey" : "mitsuba";
  scene.hash = hash_scene(files, hashed);
  return scene;
}

}  // namespace darkroom
