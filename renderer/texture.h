// Textures: a value per surface point, looked up by (u, v). Plain structs in a variant (lajolla
// style): a constant colour, a bitmap read through OpenImageIO, Mitsuba's checkerboard.
#pragma once

#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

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

using Texture = std::variant<ConstantTexture, BitmapTexture, CheckerboardTexture>;

Color eval_texture(const Texture& texture, const V2f& uv);
// The texture's mean value (for light power estimates and the albedo of the whole texture).
Color texture_mean(const Texture& texture);

// Reads an image file into a bitmap texture; UserError naming the file on failure. 8- and 16-bit
// files are decoded from sRGB unless raw.
BitmapTexture load_bitmap_texture(const std::string& path, bool raw = false);

}  // namespace darkroom
