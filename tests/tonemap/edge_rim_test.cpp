// A small very bright source must not draw a dark rim around itself: on a uniform dark side, the
// pixels one and three pixels from a hard edge have the same input luminance, so their outputs
// may differ by little. Every operator, fast and exact paths; hard edges and disks at contrasts
// 10:1 … 10⁶:1, and the procedural sky's sun (common/synthetic_sky.h). A property, not a picture.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/synthetic_sky.h"
#include "tonemap/display_encoding.h"
#include "tonemap/tone_operators.h"

namespace darkroom {
namespace {

// The largest difference allowed between the two dark-side pixels, in 8-bit sRGB codes.
constexpr int kMaxRimCodes = 8;

// An image and two pixels on the dark side of its edge, at one and three pixels from it.
struct EdgeCase {
  std::string name;
  Image image;
  int y, x_near, x_far;
};

Image grey(int width, int height, float value) {
  Image image = Image::rgb(width, height);
  std::fill(image.pixels.begin(), image.pixels.end(), value);
  return image;
}
void set_grey(Image& image, int x, int y, float value) {
  float* p = image.pixel(x, y);
  p[0] = p[1] = p[2] = value;
}

// A dark field of luminance 1 whose columns from `edge` on are `contrast` times brighter: a
// sixth of the image (the dark side near the key) or half of it (far below).
EdgeCase hard_edge(double contrast, bool half) {
  const int width = 96, height = 48, edge = half ? 48 : 80;
  Image image = grey(width, height, 1.0f);
  for (int y = 0; y < height; ++y)
    for (int x = edge; x < width; ++x) set_grey(image, x, y, float(contrast));
  return {fmt::format("edge {} 1:{:g}", half ? "1/2" : "1/6", contrast), std::move(image),
          height / 2, edge - 1, edge - 3};
}

// A dark field of luminance 1 with a disk of `radius` pixels `contrast` times brighter (pixel
// centres within the circle). The probe row passes through the centre.
EdgeCase disk(double contrast, int radius) {
  const int size = 64, centre = 32;
  Image image = grey(size, size, 1.0f);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      if ((x - centre) * (x - centre) + (y - centre) * (y - centre) <= radius * radius)
        set_grey(image, x, y, float(contrast));
  const int first_bright = centre - radius;
  return {fmt::format("disk r{} 1:{:g}", radius, contrast), std::move(image), centre,
          first_bright - 1, first_bright - 3};
}

// A bright line one pixel wide across a dark field.
EdgeCase line(double contrast) {
  const int width = 64, height = 48, column = 40;
  Image image = grey(width, height, 1.0f);
  for (int y = 0; y < height; ++y) set_grey(image, column, y, float(contrast));
  return {fmt::format("line 1:{:g}", contrast), std::move(image), height / 2, column - 1,
          column - 3};
}

// tools/demo.sh's sky (hdrgen, 1024 × 768: a sun disk of ~2e5 and radius 11.5 px over a sky of
// ~40 with the sun's glow) cropped to 256 × 160 around the sun, so that the exact paths stay
// quick. The probe row is the sun's; the pixels left of its first pixel inside the disk, where
// the glow changes the input by about 5% over the two pixels.
EdgeCase sky() {
  const SyntheticSkyParams params;
  const Image full = make_synthetic_sky(params);
  const int cx = int(0.72f * params.width), cy = int(0.25f * params.height);
  const int x0 = cx - 128, y0 = cy - 80;
  Image image = Image::rgb(256, 160);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      std::copy_n(full.pixel(x0 + x, y0 + y), 3, image.pixel(x, y));
  const int y = cy - y0;
  int first_bright = 0;
  while (image.pixel(first_bright, y)[1] < 0.5f * params.sun_radiance) ++first_bright;
  EXPECT_LT(first_bright, 128);
  return {"sky", std::move(image), y, first_bright - 1, first_bright - 3};
}

std::vector<EdgeCase> edge_cases() {
  std::vector<EdgeCase> cases;
  for (int decade2 = 2; decade2 <= 12; ++decade2) {  // 10:1 … 10⁶:1 in half decades
    const double contrast = std::pow(10.0, 0.5 * decade2);
    cases.push_back(hard_edge(contrast, false));
    cases.push_back(hard_edge(contrast, true));
    cases.push_back(line(contrast));
    for (int radius : {1, 2, 6, 12}) cases.push_back(disk(contrast, radius));
  }
  cases.push_back(sky());
  return cases;
}

int code_of(const Image& encoded, int x, int y) { return quantize_8bit(encoded.pixel(x, y)[1]); }

struct RimDepth {
  int near_code, far_code;
  int depth() const { return far_code - near_code; }  // > 0: the pixel next to the edge is darker
};

RimDepth rim_depth(const EdgeCase& c, ToneOperator op, const OperatorSettings& settings) {
  Image out = c.image;
  apply_operator(op, out, settings);
  encode_display(out, {});
  return {code_of(out, c.x_near, c.y), code_of(out, c.x_far, c.y)};
}

OperatorSettings exact_settings() {
  OperatorSettings s;
  s.reinhard_local.exact = true;
  s.durand.exact = true;
  s.drago.exact = true;
  return s;
}

void expect_no_rim(const OperatorSettings& settings, const char* path) {
  const bool print = std::getenv("DARKROOM_PRINT_RIMS") != nullptr;
  for (const EdgeCase& c : edge_cases()) {
    for (ToneOperator op : all_operators()) {
      const RimDepth r = rim_depth(c, op, settings);
      if (print)
        std::printf("[ rim ] %-6s %-15s %-20s near %3d far %3d depth %4d\n", path,
                    std::string(to_string(op)).c_str(), c.name.c_str(), r.near_code, r.far_code,
                    r.depth());
      EXPECT_LE(std::abs(r.depth()), kMaxRimCodes)
          << to_string(op) << " (" << path << ") on " << c.name << ": " << r.near_code
          << " one pixel from the edge, " << r.far_code << " three pixels from it";
    }
  }
}

// The measure sees a rim where there is one: reinhard-local without its centre guard (the paper's
// scan, --centre-ratio 0) draws the ring around the sky's sun, on both paths.
TEST(EdgeRim, ThePapersScanDrawsARimTheMeasureSees) {
  const EdgeCase c = sky();
  for (bool exact : {false, true}) {
    OperatorSettings paper;
    paper.reinhard_local.centre_ratio = 0;
    paper.reinhard_local.exact = exact;
    const RimDepth r = rim_depth(c, ToneOperator::reinhard_local, paper);
    std::printf("[ measured ] reinhard-local --centre-ratio 0%s on the sky: rim %d codes\n",
                exact ? " --exact" : "", r.depth());
    EXPECT_GT(r.depth(), 4 * kMaxRimCodes);
  }
}

TEST(EdgeRim, NoDarkRimAroundABrightSourceFastPaths) { expect_no_rim({}, "fast"); }

TEST(EdgeRim, NoDarkRimAroundABrightSourceExactPaths) { expect_no_rim(exact_settings(), "exact"); }

}  // namespace
}  // namespace darkroom
