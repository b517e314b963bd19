// BSDFs (their wrappers and torrey's models; Mitsuba's are in bsdf_objects.cpp) and shapes from
// their XML objects, each parameter read with its default here.
#include "common/error.h"
#include "renderer/scene/scene_builder.h"
#include "renderer/shape/mesh_io.h"

namespace darkroom {

std::string resolve_file(const BuildContext& ctx, const Property& p, const std::string& filename) {
  return resolve_scene_path(filename, p.where, ctx.scene_file, ctx.search_folders, ctx.root);
}

namespace {

void warn(BuildContext& ctx, const Location& where, const std::string& text) {
  ctx.scene.warnings.push_back(fmt::format("{}: {}", where.str(), text));
}

// The shape must have every mesh attribute its BSDF reads.
void check_mesh_attributes(const BuildContext& ctx, const SceneObject& o, const Shape& shape) {
  const auto names = ctx.bsdf_mesh_attributes.find(shape.bsdf);
  if (names == ctx.bsdf_mesh_attributes.end()) return;
  const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry);
  for (const std::string& name : names->second) {
    if (mesh && find_mesh_attribute(mesh->attributes, name)) continue;
    std::string present;
    if (mesh)
      for (const MeshAttribute& a : mesh->attributes) present += (present.empty() ? "" : ", ") + a.name;
    fail_at(o.where, fmt::format("shape '{}' has no mesh attribute '{}' for its BSDF's "
                                 "mesh_attribute texture (it has: {})",
                                 o.type, name, present.empty() ? "none" : present));
  }
}

// Mitsuba 3's bumpmap (a height texture, any name, and scale) or normalmap (texture
// `normalmap`), with their flip_invalid_normals and use_shadowing_function (both true).
ShadingPerturbation read_perturbation(BuildContext& ctx, SceneObject& o) {
  ShadingPerturbation p;
  if (o.type == "bumpmap") {
    auto textures = o.children_with("texture");
    if (textures.size() != 1) fail_at(o.where, "bumpmap needs exactly one nested <texture>");
    BumpMap bump;
    bump.height = build_texture(ctx, *textures[0]);
    if (!std::holds_alternative<BitmapTexture>(bump.height) &&
        !std::holds_alternative<ConstantTexture>(bump.height))
      fail_at(textures[0]->where,
              "bumpmap: the height must be a bitmap (a texture whose gradient is known)");
    bump.scale = float(o.get_float("scale", 1));
    p.map = bump;
  } else {
    auto textures = o.children_with("texture", "normalmap");
    if (textures.empty()) fail_at(o.where, "normalmap needs a <texture name=\"normalmap\">");
    p.map = NormalMap{build_texture(ctx, *textures[0])};
  }
  p.flip_invalid_normals = o.get_boolean("flip_invalid_normals", true);
  p.shadowing = o.get_boolean("use_shadowing_function", true);
  return p;
}

// The single nested or referenced BSDF of a wrapper (twosided).
SceneObject& inner_bsdf(SceneObject& o) {
  auto inner = o.children_with("bsdf");
  if (inner.size() != 1)
    fail_at(o.where, fmt::format("bsdf '{}' needs exactly one nested <bsdf>", o.type));
  return *inner[0];
}

// Mitsuba 0.6's phong: diffuse_reflectance (0.5), specular_reflectance (0.2), exponent (30).
// Constant reflectances summing to more than 1 in a channel are scaled down, as Mitsuba 0.6's
// ensureEnergyConservation does.
MitsubaPhongBsdf build_mitsuba_phong(BuildContext& ctx, SceneObject& o) {
  MitsubaPhongBsdf b;
  b.diffuse = build_texture_parameter(ctx, o, "diffuse_reflectance", Color(0.5f));
  b.specular = build_texture_parameter(ctx, o, "specular_reflectance", Color(0.2f));
  if (!o.children_with("texture", "exponent").empty())
    fail_at(o.where, "phong: a textured 'exponent' is not supported; give a number");
  b.exponent = float(o.get_float("exponent", 30));
  if (!(b.exponent >= 0)) fail_at(o.where, fmt::format("phong: exponent {} must be >= 0", b.exponent));
  const auto* d = std::get_if<ConstantTexture>(&b.diffuse);
  const auto* sp = std::get_if<ConstantTexture>(&b.specular);
  if (d && sp) {
    float most = 0;
    for (int k = 0; k < 3; ++k) most = std::max(most, d->value[k] + sp->value[k]);
    if (most > 1) {
      warn(ctx, o.where, fmt::format("phong: diffuse + specular reflectance reach {}; both scaled "
                                     "by 1/{} (as Mitsuba 0.6 does)", most, most));
      b.diffuse = ConstantTexture{d->value / most};
      b.specular = ConstantTexture{sp->value / most};
    }
  }
  const float ld = luminance(texture_mean(b.diffuse)), ls = luminance(texture_mean(b.specular));
  b.specular_sampling_weight = ld + ls > 0 ? ls / (ld + ls) : 0.5f;
  return b;
}

// Which dialect a 0.x file's plastic or phong was read in, and why (legacy_dialect.h): the two
// models differ, so the choice is always said.
void note_dialect(BuildContext& ctx, const SceneObject& o) {
  if (o.mitsuba3) return;
  const std::string why =
      ctx.dialect.overridden ? "--dialect" : o.torrey ? "torrey's mark at " + ctx.dialect.reason
                                                      : "the scene has none of torrey's marks";
  warn(ctx, o.where,
       fmt::format("{} read as {}'s ({}); --dialect {} reads {}'s", o.type,
                   o.torrey ? "torrey" : "Mitsuba 0.6", why, o.torrey ? "mitsuba" : "torrey",
                   o.torrey ? "Mitsuba 0.6" : "torrey"));
}

BsdfModel build_model(BuildContext& ctx, SceneObject& o) {
  const std::string& type = o.type;
  if (type == "plastic" || type == "phong") note_dialect(ctx, o);
  if (auto model = build_mitsuba_bsdf(ctx, o)) return *model;
  if (type == "phong" && !o.mitsuba3 && !o.torrey) return build_mitsuba_phong(ctx, o);
  if (type == "diffuse")
    return DiffuseBsdf{build_texture_parameter(ctx, o, "reflectance", Color(0.5f))};
  if (type == "mirror") return MirrorBsdf{build_texture_parameter(ctx, o, "reflectance", Color(1))};
  if (type == "plastic") {
    PlasticBsdf p;
    // torrey names the base colour `reflectance`, Mitsuba `diffuseReflectance`.
    p.diffuse = build_texture_parameter(
        ctx, o, o.has("reflectance") ? "reflectance" : "diffuse_reflectance", Color(0.5f));
    p.specular = o.get_color("specular_reflectance", Color(1));
    if (o.has("eta")) {
      p.eta = float(o.get_float("eta", 1.5));
    } else {
      p.eta = float(read_ior(o, "int_ior", "polypropylene") / read_ior(o, "ext_ior", "air"));
    }
    if (o.has("nonlinear")) {
      o.get_boolean("nonlinear", false);
      warn(ctx, o.where, "plastic 'nonlinear' not supported; internal scattering ignored");
    }
    if (!(p.eta > 0)) fail_at(o.where, "plastic needs a positive index of refraction");
    return p;
  }
  auto exponent = [&](double fallback) {
    double n = o.get_float("exponent", fallback);
    if (!(n >= 0)) fail_at(o.where, fmt::format("bsdf '{}': exponent {} must be >= 0", type, n));
    return float(n);
  };
  if (type == "phong") {
    // Mitsuba's phong has diffuse + specular parts; torrey's a single lobe of `reflectance`.
    const char* name = o.has("specular_reflectance") ? "specular_reflectance" : "reflectance";
    if (o.has("diffuse_reflectance"))
      warn(ctx, o.where, "phong 'diffuseReflectance' not supported (single lobe); ignored");
    if (Property* p = o.find("diffuse_reflectance")) p->used = true;
    return PhongBsdf{build_texture_parameter(ctx, o, name, Color(0.5f)), exponent(30)};
  }
  if (type == "blinn" || type == "blinnphong" || type == "blinn_phong")
    return BlinnPhongBsdf{build_texture_parameter(ctx, o, "reflectance", Color(0.5f)),
                          exponent(30)};
  if (type == "blinn_microfacet")
    return BlinnMicrofacetBsdf{build_texture_parameter(ctx, o, "reflectance", Color(1)),
                               exponent(30)};
  fail_at(o.where,
          fmt::format("bsdf type '{}' is not supported (diffuse, dielectric, thindielectric, "
                      "roughdielectric, conductor, roughconductor, plastic, roughplastic, "
                      "principled, principledthin, blendbsdf, twosided, mask, bumpmap, "
                      "normalmap; torrey's mirror, phong, blinn, blinn_microfacet)",
                      type));
}

}  // namespace

int build_bsdf(BuildContext& ctx, SceneObject& object) {
  auto cached = ctx.bsdf_index.find(&object);
  if (cached != ctx.bsdf_index.end()) return cached->second;
  std::vector<std::string> outer_names = std::move(ctx.mesh_attribute_names);
  ctx.mesh_attribute_names.clear();
  Bsdf bsdf = make_bsdf(ctx, object);
  int index = int(ctx.scene.bsdfs.size());
  ctx.scene.bsdfs.push_back(std::move(bsdf));
  ctx.bsdf_index[&object] = index;
  if (!ctx.mesh_attribute_names.empty())
    ctx.bsdf_mesh_attributes[index] = ctx.mesh_attribute_names;
  ctx.mesh_attribute_names = std::move(outer_names);
  return index;
}

Bsdf make_bsdf(BuildContext& ctx, SceneObject& object) {
  Bsdf bsdf;
  SceneObject* model = &object;
  // The wrappers, in any order: twosided (both faces), mask (opacity), bumpmap and normalmap
  // (the shading frame).
  while (model->type == "twosided" || model->type == "mask" || model->type == "bumpmap" ||
         model->type == "normalmap") {
    if (model->type == "twosided") {
      if (bsdf.two_sided) fail_at(model->where, "a twosided inside a twosided");
      bsdf.two_sided = true;
    } else if (model->type == "bumpmap" || model->type == "normalmap") {
      if (bsdf.perturbation)
        fail_at(model->where, "one bumpmap or normalmap per BSDF (they are not combined)");
      bsdf.perturbation = read_perturbation(ctx, *model);
    } else {
      if (bsdf.opacity) fail_at(model->where, "a mask inside a mask is not supported");
      bsdf.opacity = build_scalar_texture_parameter(ctx, *model, "opacity", 0.5f);
    }
    SceneObject& inner = inner_bsdf(*model);
    model->report_unused(ctx.scene.warnings);
    model = &inner;
  }
  bsdf.model = build_model(ctx, *model);
  if (bsdf.two_sided && bsdf_transmits(bsdf.model))
    fail_at(object.where, fmt::format("twosided cannot wrap '{}': dielectrics are two-sided by "
                                      "nature (Mitsuba 3 refuses it too)",
                                      model->type));
  model->report_unused(ctx.scene.warnings);
  return bsdf;
}

void build_shape(BuildContext& ctx, SceneObject& o) {
  if (o.type == "shapegroup") return;  // built where an instance names it
  if (o.type == "instance") {
    build_instance(ctx, o);
    return;
  }
  if (std::optional<Shape> shape = build_plain_shape(ctx, o))
    ctx.scene.shapes.push_back(std::move(*shape));
}

std::optional<Shape> build_plain_shape(BuildContext& ctx, SceneObject& o) {
  Shape shape;
  bool empty = false;  // a mesh file with no triangle: nothing to trace or to sample as a light
  const M44f to_world = o.get_transform("to_world", M44f());
  shape.geometry = build_geometry(ctx, o, to_world, empty);
  shape.world_to_object = to_world.inverse();
  shape.flip_normals = o.get_boolean("flip_normals", false);

  auto bsdfs = o.children_with("bsdf");
  if (bsdfs.size() > 1) fail_at(o.where, "a shape takes one BSDF");
  if (!bsdfs.empty()) {
    shape.bsdf = build_bsdf(ctx, *bsdfs[0]);
  } else {
    // Mitsuba's default (0.5, 0.6 and 3 alike): a diffuse BSDF of reflectance 0.5, or 0 for
    // an emitter, which reflects nothing (src/render/shape.cpp; 0.6's src/librender/shape.cpp).
    const bool emits = !o.children_with("emitter").empty();
    shape.bsdf = int(ctx.scene.bsdfs.size());
    ctx.scene.bsdfs.push_back(
        Bsdf{DiffuseBsdf{ConstantTexture{Color(emits ? 0.0f : 0.5f)}}, false, std::nullopt});
  }
  check_mesh_attributes(ctx, o, shape);
  for (auto& emitter : o.children_with("emitter")) {
    // Area sampling picks (phi, z) uniformly: uniform in area only on a circular tube.
    if (std::holds_alternative<SdfGrid>(shape.geometry))
      fail_at(emitter->where, "an sdfgrid cannot emit (Mitsuba refuses it too: it has no area)");
    if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry); cylinder && !cylinder->circular)
      fail_at(emitter->where, "an emitting cylinder must have circular cross-sections (its "
                              "to_world may not shear it or scale its x and y differently)");
    if (emitter->type != "area")
      fail_at(
          emitter->where,
          fmt::format("emitter '{}' cannot be attached to a shape (only 'area')", emitter->type));
    if (!emitter->children_with("texture", "radiance").empty()) {
      // Mitsuba 3's textured area light: the texture at the point's uv, sampled by area.
      shape.emission_texture = build_texture_parameter(ctx, *emitter, "radiance", Color(1));
      if (std::holds_alternative<MarbleTexture>(*shape.emission_texture))
        fail_at(emitter->where, "an area emitter's 'radiance' must be a 2-D texture (bitmap, "
                                "checkerboard), not 'marble'");
      shape.emission = texture_mean(*shape.emission_texture);
    } else {
      shape.emission = emitter->get_color("radiance", Color(1));
    }
    emitter->report_unused(ctx.scene.warnings);
  }
  for (const ObjectChild& child : o.children) {
    const std::string& tag = child.object->tag;
    if (tag != "bsdf" && tag != "emitter")
      ctx.scene.warnings.push_back(fmt::format("{}: <{}> inside a shape is not supported; ignored",
                                               child.object->where.str(), tag));
    child.looked_up = true;  // warned above, or built
  }
  o.report_unused(ctx.scene.warnings);
  if (empty) return std::nullopt;
  return shape;
}

}  // namespace darkroom
