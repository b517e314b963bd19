// Textures from their XML objects (bitmap, checkerboard, Darkroom's marble, Mitsuba 3's
// mesh_attribute and rawconstant), each parameter read with its default here.
#include <filesystem>

#include "common/error.h"
#include "renderer/scene/scene_builder.h"

namespace darkroom {

namespace fs = std::filesystem;

namespace {

void warn(BuildContext& ctx, const Location& where, const std::string& text) {
  ctx.scene.warnings.push_back(fmt::format("{}: {}", where.str(), text));
}

// The uv transform of a texture: Mitsuba 3's to_uv (its 2-D affine part: the transform applied to
// (u, v, 0)); in 0.6 files also uscale, vscale, uoffset, voffset (uv * scale + offset, after to_uv).
M44f texture_uv_transform(SceneObject& t) {
  M44f to_uv = t.get_transform("to_uv", M44f());
  if (t.mitsuba3) return to_uv;  // uscale & co. are 0.6 parameters (unused ones are reported)
  M44f legacy;
  legacy.setScale(V3f(float(t.get_float("uscale", 1)), float(t.get_float("vscale", 1)), 1));
  legacy[3][0] = float(t.get_float("uoffset", 0));
  legacy[3][1] = float(t.get_float("voffset", 0));
  return to_uv * legacy;  // row vectors: to_uv first
}

}  // namespace

Texture build_texture(BuildContext& ctx, SceneObject& t) {
  Texture result;
  if (t.type == "bitmap") {
    Property* p = t.find("filename");
    if (!p) fail_at(t.where, "texture 'bitmap' needs a 'filename'");
    std::string path = resolve_file(ctx, *p, t.get_string("filename", ""));
    if (!fs::is_regular_file(path))
      fail_at(p->where, fmt::format("texture file '{}' does not exist", path));
    const bool raw = t.get_boolean("raw", false);
    const std::string key = path + (raw ? "\n(raw)" : "");
    auto it = ctx.bitmaps.find(key);
    if (it == ctx.bitmaps.end()) {
      it = ctx.bitmaps.emplace(key, load_bitmap_texture(path, raw)).first;
      ctx.referenced_files.push_back(path);
    }
    BitmapTexture bitmap = it->second;
    bitmap.to_uv = texture_uv_transform(t);
    std::string filter = t.get_string("filter_type", "bilinear");
    if (filter == "nearest") {
      bitmap.filter = TextureFilter::Nearest;
    } else if (filter == "ewa" || filter == "trilinear") {  // Mitsuba 0.6's MIP-mapped filters
      warn(ctx, t.where, fmt::format("filterType '{}' mapped to bilinear (no MIP-mapping)", filter));
    } else if (filter != "bilinear") {
      fail_at(t.where, fmt::format("filter_type '{}' is not bilinear or nearest", filter));
    }
    std::string wrap = t.get_string("wrap_mode", "repeat");
    if (wrap == "mirror") {
      bitmap.wrap = TextureWrap::Mirror;
    } else if (wrap == "clamp") {
      bitmap.wrap = TextureWrap::Clamp;
    } else if (wrap == "zero" || wrap == "one") {  // Mitsuba 0.6's constant borders
      bitmap.wrap = TextureWrap::Clamp;
      warn(ctx, t.where, fmt::format("wrapMode '{}' mapped to clamp", wrap));
    } else if (wrap != "repeat") {
      fail_at(t.where, fmt::format("wrap_mode '{}' is not repeat, mirror or clamp", wrap));
    }
    if (t.has("gamma")) {
      t.get_float("gamma", 0);
      warn(ctx, t.where, "gamma not supported; LDR files decoded as sRGB (or kept with raw), HDR as linear");
    }
    std::string format = t.get_string("format", "auto");  // storage precision: ours is float
    if (format != "auto" && format != "variant" && format != "fp16")
      fail_at(t.where, fmt::format("format '{}' is not auto, variant or fp16", format));
    if (Property* accel = t.find("accel")) accel->used = true;  // GPU texture units: no meaning here
    result = bitmap;
  } else if (t.type == "checkerboard") {
    CheckerboardTexture c;
    for (const char* name : {"color0", "color1"})
      if (!t.children_with("texture", name).empty())
        fail_at(t.where, fmt::format("checkerboard '{}' as a texture is not supported; give a colour", name));
    c.color0 = t.get_color("color0", c.color0);
    c.color1 = t.get_color("color1", c.color1);
    c.to_uv = texture_uv_transform(t);
    c.truncate = !t.mitsuba3;
    result = c;
  } else if (t.type == "marble") {
    // Darkroom's own solid texture (Mitsuba has none): Perlin marble at the object-space point.
    MarbleTexture m;
    m.marble.scale = float(t.get_float("scale", m.marble.scale));
    const std::int64_t octaves = t.get_integer("octaves", m.marble.octaves);
    if (octaves < 1 || octaves > 24)
      fail_at(t.where, fmt::format("marble octaves {} is not between 1 and 24", octaves));
    m.marble.octaves = int(octaves);
    m.marble.frequency = float(t.get_float("frequency", m.marble.frequency));
    m.marble.amplitude = float(t.get_float("amplitude", m.marble.amplitude));
    m.marble.color0 = t.get_color("color0", m.marble.color0);
    m.marble.color1 = t.get_color("color1", m.marble.color1);
    result = m;
  } else if (t.type == "mesh_attribute") {
    MeshAttributeTexture m;
    m.name = t.get_string("name", "");
    if (m.name.rfind("vertex_", 0) != 0 && m.name.rfind("face_", 0) != 0)
      fail_at(t.where, fmt::format("mesh_attribute 'name' must start with vertex_ or face_ (is "
                                   "'{}')",
                                   m.name));
    m.scale = float(t.get_float("scale", 1));
    // The shapes using it must have the attribute: build_plain_shape checks.
    ctx.mesh_attribute_names.push_back(m.name);
    result = m;
  } else if (t.type == "rawconstant") {
    // Mitsuba 3's constant that is no colour (normal maps): a number or a vector, as it is.
    Property* p = t.find("value");
    if (!p) fail_at(t.where, "texture 'rawconstant' needs a 'value'");
    if (std::holds_alternative<V3f>(p->value)) {
      result = ConstantTexture{t.get_point("value", V3f(0))};
    } else {
      result = ConstantTexture{t.get_color("value", Color(0))};  // a number or an <rgb>
    }
  } else {
    fail_at(t.where, fmt::format("texture type '{}' is not supported (bitmap, checkerboard, "
                                 "marble, mesh_attribute, rawconstant)",
                                 t.type));
  }
  t.report_unused(ctx.scene.warnings);
  return result;
}

Texture build_texture_parameter(BuildContext& ctx, SceneObject& owner, const std::string& name,
                                const Color& fallback) {
  auto textures = owner.children_with("texture", name);
  if (!textures.empty()) {
    if (owner.has(name))
      fail_at(owner.where, fmt::format("'{}' given both as a value and as a texture", name));
    return build_texture(ctx, *textures[0]);
  }
  return ConstantTexture{owner.get_color(name, fallback)};
}

Texture build_scalar_texture_parameter(BuildContext& ctx, SceneObject& owner,
                                       const std::string& name, float fallback) {
  Texture texture = build_texture_parameter(ctx, owner, name, Color(fallback));
  // Mitsuba 3's checkerboard.cpp gives a scalar lookup (eval_1: roughness, opacity, weights)
  // color0 where the colour lookup (eval) gives color1 and vice versa; Mitsuba 3 files are
  // written against that.
  auto* checks = std::get_if<CheckerboardTexture>(&texture);
  if (checks && owner.mitsuba3) std::swap(checks->color0, checks->color1);
  return texture;
}

}  // namespace darkroom
