// FreeType text for the contact sheet. See text_render.h.
#include "tonemap/text_render.h"

#include <fontconfig/fontconfig.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <string>

#include "common/error.h"

namespace darkroom {

struct TextRenderer::Face {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  ~Face() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

namespace {

// The file of the best match for `family` among the fonts fontconfig knows.
std::string font_file(std::string_view family) {
  const std::string name(family);
  FcPattern* pattern = FcNameParse(reinterpret_cast<const FcChar8*>(name.c_str()));
  if (!pattern) fail("--sheet: bad font pattern '{}'", name);
  FcPatternAddBool(pattern, FC_SCALABLE, FcTrue);
  FcConfigSubstitute(nullptr, pattern, FcMatchPattern);
  FcDefaultSubstitute(pattern);
  FcResult result = FcResultNoMatch;
  FcPattern* match = FcFontMatch(nullptr, pattern, &result);
  FcPatternDestroy(pattern);
  std::string path;
  FcChar8* file = nullptr;
  if (match && FcPatternGetString(match, FC_FILE, 0, &file) == FcResultMatch) path = reinterpret_cast<const char*>(file);
  if (match) FcPatternDestroy(match);
  if (path.empty()) fail("--sheet: fontconfig finds no font for '{}' (install fonts-dejavu-core)", name);
  return path;
}

}  // namespace

TextRenderer::TextRenderer(std::string_view family, int pixels) : face_(std::make_unique<Face>()) {
  const std::string path = font_file(family);
  if (FT_Init_FreeType(&face_->library)) fail("--sheet: FreeType failed to start");
  if (FT_New_Face(face_->library, path.c_str(), 0, &face_->face)) fail("--sheet: FreeType cannot open the font {}", path);
  if (FT_Set_Pixel_Sizes(face_->face, 0, FT_UInt(pixels))) fail("--sheet: the font {} has no size {}", path, pixels);
}

TextRenderer::~TextRenderer() = default;

int TextRenderer::ascent() const { return int(face_->face->size->metrics.ascender >> 6); }
int TextRenderer::line_height() const { return int(face_->face->size->metrics.height >> 6); }

int TextRenderer::width(std::string_view text) const {
  int pen = 0;
  for (unsigned char c : text)
    if (!FT_Load_Char(face_->face, c, FT_LOAD_DEFAULT)) pen += int(face_->face->glyph->advance.x >> 6);
  return pen;
}

int TextRenderer::draw(Image& image, int x, int y, std::string_view text, TextColour colour) const {
  const int baseline = y + ascent();
  const float ink[3] = {colour.r, colour.g, colour.b};
  int pen = x;
  for (unsigned char c : text) {
    if (FT_Load_Char(face_->face, c, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot glyph = face_->face->glyph;
    const FT_Bitmap& bitmap = glyph->bitmap;
    for (unsigned row = 0; row < bitmap.rows; ++row) {
      const int py = baseline - glyph->bitmap_top + int(row);
      if (py < 0 || py >= image.height) continue;
      for (unsigned col = 0; col < bitmap.width; ++col) {
        const int px = pen + glyph->bitmap_left + int(col);
        if (px < 0 || px >= image.width) continue;
        const float coverage = bitmap.buffer[row * unsigned(bitmap.pitch) + col] / 255.0f;
        float* p = image.pixel(px, py);
        for (int i = 0; i < 3; ++i) p[i] += coverage * (ink[i] - p[i]);
      }
    }
    pen += int(glyph->advance.x >> 6);
  }
  return pen;
}

}  // namespace darkroom
