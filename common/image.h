// The one image type of Darkroom: float samples, interleaved, top row first.
//
// Layout: pixel (x, y) of the data window, channel c, is pixels[(y * width + x) * channels + c].
// Channels are named (EXR order as we keep them: "R","G","B"[,"A"], then any extra channels the
// renderer writes). Colour images are RGB or RGBA; colour is stored as in EXR, i.e. RGB associated
// (premultiplied) with A when there is alpha.
// The data window (the pixels we hold) and the display window (the frame they sit in) are kept
// apart, in EXR's convention: origin and size in display coordinates.
#pragma once

#include <cassert>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "common/plane_buffer.h"

namespace darkroom {

struct Window {
  int x = 0, y = 0;           // origin (top-left pixel) in display coordinates
  int width = 0, height = 0;  // size in pixels
  bool operator==(const Window&) const = default;
};

// Header attributes that travel with an image (EXR attributes, PNG/TIFF text fields).
using AttributeValue = std::variant<int, float, double, std::string>;
using Attributes = std::map<std::string, AttributeValue>;

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channel_names;
  // Large buffers go on transparent huge pages (plane_buffer.h): faulting in a fresh 200 MB
  // image with 4 KiB pages took longer than any operator run on it.
  PlaneVector<float> pixels;
  Window data_window;     // where these pixels sit (size == width x height)
  Window display_window;  // the frame; equal to data_window unless the file said otherwise
  Attributes attributes;

  Image() = default;
  // A zero-filled image whose data and display windows are both (0, 0, width, height).
  Image(int width_, int height_, std::vector<std::string> names);
  // The same with its samples left unwritten, for a caller that writes every one of them (a
  // reader): zero-filling 200 MB costs a pass of its own.
  struct Unfilled {};
  Image(int width_, int height_, std::vector<std::string> names, Unfilled);
  static Image rgb(int width, int height) { return Image(width, height, {"R", "G", "B"}); }
  static Image rgba(int width, int height) { return Image(width, height, {"R", "G", "B", "A"}); }

  bool empty() const { return width == 0 || height == 0; }
  std::size_t pixel_count() const { return std::size_t(width) * std::size_t(height); }
  bool has_alpha() const { return channels == 4 && channel_names[3] == "A"; }
  // Index of a named channel, or -1.
  int channel_index(const std::string& name) const;

  float* pixel(int x, int y) {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    return pixels.data() + (std::size_t(y) * width + x) * channels;
  }
  const float* pixel(int x, int y) const {
    assert(x >= 0 && x < width && y >= 0 && y < height);
    return pixels.data() + (std::size_t(y) * width + x) * channels;
  }
  float& at(int x, int y, int c) { return pixel(x, y)[c]; }
  float at(int x, int y, int c) const { return pixel(x, y)[c]; }
};

// The pixels of `region` (in data-window pixel coordinates, inside the image) as a new image of
// the same channels, with no attributes and windows (0, 0, region size).
Image crop(const Image& image, const Window& region);

}  // namespace darkroom
