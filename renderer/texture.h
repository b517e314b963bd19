// Textures: a value per surface point, looked up by (u, v) or, for the solid marble, by the point
// in the shape's object space. Plain structs in a variant (lajolla style): a constant colour, a
// bitmap read through common's read_image, Mitsuba's checkerboard, Darkroom's marble.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "renderer/math.h"
#include "renderer/texture/mesh_attribute.h"
#include "renderer/texture/perlin_noise.h"

namespace darkroom {

// Where a texture is looked up: the surface's uv and the hit point in the shape's object space
// (its to_world undone), which solid textures use. From a uv alone (tests, uv-only callers) the
// object point is the origin.
struct TextureCoords {
  V2f uv{0, 0};
  V3f object_point{0, 0, 0};
  MeshAttributeSite mesh;  // on a mesh: where its attributes are read
  TextureCoords() = default;
  TextureCoords(const V2f& uv_) : uv(uv_) {}  // NOLINT: implicit, a uv is a lookup
  TextureCoords(const V2f& uv_, const V3f& object_point_) : uv(uv_), object_point(object_point_) {}
};

struct ConstantTexture {
  Color value{0.5f};
};

// Mitsuba's filter_type: bilinear between texel centres, or the nearest texel.
enum class TextureFilter { Bilinear, Nearest };
// Mitsuba's wrap_mode, for uv outside [0, 1): tile, tile mirrored at every edge, or hold the edge.
enum class TextureWrap { Repeat, Mirror, Clamp };

// Linear RGB texels, top row first. Mitsuba's placement (both versions): uv (0, 0) is the top-left
// corner of the image, v grows downwards (OBJ files' v = 0 at the bottom reaches it through the OBJ
// loader's flip_tex_coords), texel (i, j) has its centre at ((i + 1/2) / W, (j + 1/2) / H).
// LDR files are decoded from sRGB at load time unless `raw` (Mitsuba's raw = false).
struct BitmapTexture {
  std::shared_ptr<const std::vector<Color>> texels;
  int width = 0, height = 0;
  M44f to_uv;  // applied to (u, v, 0) first: Mitsuba 3's to_uv, or 0.6's uscale/uoffset/...
  TextureFilter filter = TextureFilter::Bilinear;
  TextureWrap wrap = TextureWrap::Repeat;
};

// Mitsuba's checkerboard: with (u', v') = to_uv(u, v), color0 where frac(u') > 1/2 and
// frac(v') > 1/2 agree, color1 where they differ (checks half a unit wide). Mitsuba 0.6 took the
// integer part by truncation, which doubles the checks straddling u' = 0 or v' = 0: `truncate`.
struct CheckerboardTexture {
  Color color0{0.4f}, color1{0.2f};
  M44f to_uv;
  bool truncate = false;
};

// Perlin marble (a Darkroom extension): veins through the object, evaluated at the
// object-space hit point (perlin_noise.h).
struct MarbleTexture {
  MarbleParameters marble;
};

// Mitsuba 3's mesh_attribute: a mesh's attribute `name` (vertex_* or face_*) times scale.
struct MeshAttributeTexture {
  std::string name;
  float scale = 1;
};

using Texture = std::variant<ConstantTexture, BitmapTexture, CheckerboardTexture, MarbleTexture,
                             MeshAttributeTexture>;

Color eval_texture_lookup(const Texture& texture, const TextureCoords& at);
// Inline for the constant colour, which most materials have: no call per BSDF evaluation.
inline Color eval_texture(const Texture& texture, const TextureCoords& at) {
  if (const auto* constant = std::get_if<ConstantTexture>(&texture)) return constant->value;
  return eval_texture_lookup(texture, at);
}
// The gradient of the texture's luminance in (u, v), as Mitsuba 3's eval_1_grad (bitmap.cpp):
// a bilinear bitmap's exact derivative within its texel square (through to_uv's linear part), 0
// for nearest lookups and piecewise constant textures. Bump maps take only bitmaps and constants.
// (Mitsuba multiplies by the resolution after to_uv's linear part, not before: the same unless
// a non-square bitmap's to_uv rotates or shears.)
V2f eval_texture_gradient(const Texture& texture, const TextureCoords& at);

// The texture's mean value (for light power estimates and the albedo of the whole texture). A
// mesh attribute's is unknown without its mesh: 0.5 (the plastics take the mean only to choose
// between their lobes, which changes the noise, not the expected image).
Color texture_mean(const Texture& texture);

// Reads an image file into a bitmap texture; UserError naming the file on failure. 8- and 16-bit
// files are decoded from sRGB unless raw.
BitmapTexture load_bitmap_texture(const std::string& path, bool raw = false);

}  // namespace darkroom
