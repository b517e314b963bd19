// Text drawn into an image, for the contact sheet's labels: FreeType renders the glyphs of a font
// that fontconfig finds (DejaVu Sans, Debian's fonts-dejavu-core), anti-aliased, blended over the
// image's R, G, B.
#pragma once

#include <memory>
#include <string_view>

#include "common/image.h"

namespace darkroom {

struct TextColour {
  float r = 1, g = 1, b = 1;
};

class TextRenderer {
 public:
  // `family` is a fontconfig pattern, e.g. "DejaVu Sans" or "DejaVu Sans:bold"; `pixels` the em
  // height. UserError when fontconfig finds no scalable font or FreeType cannot open it.
  TextRenderer(std::string_view family, int pixels);
  ~TextRenderer();
  TextRenderer(const TextRenderer&) = delete;
  TextRenderer& operator=(const TextRenderer&) = delete;

  // Width in pixels of `text` (ASCII) set on one line.
  int width(std::string_view text) const;
  // Distance from the top of a line to its baseline, and from one baseline to the next.
  int ascent() const;
  int line_height() const;

  // Draws `text` with the top of its line at (x, y); glyphs outside the image are cut. Returns the
  // pen position after the last glyph.
  int draw(Image& image, int x, int y, std::string_view text, TextColour colour) const;

 private:
  struct Face;
  std::unique_ptr<Face> face_;
};

}  // namespace darkroom
