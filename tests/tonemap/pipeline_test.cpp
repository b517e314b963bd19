// The CLI's in-memory pipeline (tonemap_image) on real photographs: every shared HDR file, every
// operator; lossless variants agree; the report's radiance-scaling experiment.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "common/image_io.h"
#include "tests/support/test_support.h"
#include "tests/tonemap/scale_check.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/batch.h"
#include "tonemap/luminance.h"
#include "tonemap/percentiles.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;

const DisplayEncodingParams kSrgb{};

Image tonemap_file(const Image& raw, ToneOperator op, const OperatorSettings& settings = {}) {
  Image fixed = raw;
  fix_bad_pixels(fixed, BadPixelPolicy::clamp);
  return tonemap_image(fixed, op, settings, kSrgb, /*associated_output=*/false);
}

TEST(PipelineOnSharedImages, EveryFileEveryOperatorGivesAFiniteImageOfTheRightSize) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  const std::vector<std::string> names = darkroom::testing::manifest_file_names(hdr);
  ASSERT_GE(names.size(), 18u) << "MANIFEST.tsv lists fewer images than expected";
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const Image raw = read_image((hdr / name).string());
    for (ToneOperator op : all_operators()) {
      SCOPED_TRACE(std::string(to_string(op)));
      const Image out = tonemap_file(raw, op);
      EXPECT_EQ(out.width, raw.width);
      EXPECT_EQ(out.height, raw.height);
      EXPECT_EQ(out.data_window, raw.data_window);
      EXPECT_EQ(out.display_window, raw.display_window);
      std::size_t bad = 0, lit = 0;
      for (float v : out.pixels) {
        bad += !(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
        lit += v > 0.0f;
      }
      EXPECT_EQ(bad, 0u) << "samples outside [0, 1] or not finite";
      // A view transform has no key: a photograph exposed far below 0.18 stays dark (e.g. the
      // candle's median luminance is 0.0003).
      if (!is_view_transform(op)) EXPECT_GT(lit, out.pixels.size() / 10) << "output mostly black";
      EXPECT_EQ(std::get<std::string>(out.attributes.at("darkroom:operator")), to_string(op));
    }
  }
}

TEST(PipelineOnSharedImages, LosslessCompressionsGiveIdenticalOutputs) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  const Image none = read_image((hdr / "exr_comp_none.exr").string());
  const Image rle = read_image((hdr / "exr_comp_rle.exr").string());
  for (ToneOperator op : all_operators()) {
    SCOPED_TRACE(std::string(to_string(op)));
    EXPECT_EQ(tonemap_file(none, op).pixels, tonemap_file(rle, op).pixels);
  }
}

using testing::black_pixels;
using testing::is_black;

// A camera's black clip: the pixels darker than the `percent` percentile of luminance set to 0.
void clip_darkest_to_black(Image& image, double percent) {
  const std::vector<float> lum = luminance(image, kReinhardWeights);
  const double threshold = percentile(lum, percent);
  for (std::size_t i = 0; i < lum.size(); ++i)
    if (lum[i] <= threshold) std::fill_n(image.pixels.data() + i * image.channels, 3, 0.0f);
}

// The 128×128 window (on a 32-pixel grid) whose pixels are most evenly black and not black.
Window most_mixed_window(const Image& image, int side = 128) {
  Window best{0, 0, std::min(side, image.width), std::min(side, image.height)};
  std::size_t best_score = 0;
  for (int y0 = 0; y0 + best.height <= image.height; y0 += 32)
    for (int x0 = 0; x0 + best.width <= image.width; x0 += 32) {
      std::size_t black = 0;
      for (int y = y0; y < y0 + best.height; ++y)
        for (int x = x0; x < x0 + best.width; ++x) black += is_black(image.pixel(x, y));
      const std::size_t score = std::min(black, std::size_t(best.width) * best.height - black);
      if (score > best_score) best_score = score, best.x = x0, best.y = y0;
    }
  return best;
}

// The report lit its bathroom at radiance 30, 300, 1000, 3000 and found the displayed images
// differ; a tone mapper whose parameters come from the image must not care about the scale. The
// photographs as plain RGB (what a brighter exposure really looks like: scaling an RGBA file's
// colour and alpha together leaves the straight colour unchanged), bad pixels clamped as the CLI
// does. multipart has black pixels of its own (22%); the others get a camera's black clip of their
// darkest 0.3%, the case the paper's absolute δ got wrong (reinhard-local moved by up to 43
// codes). Every operator's fast path on the whole image; the exact paths on the 128×128 window
// most evenly black and not (the brute-force bilateral filter is slow by design).
TEST(PipelineOnSharedImages, ScalingTheRadianceChangesNoCodeValueByMoreThanOne) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  for (const char* name : {"oei_Desk.exr", "exr_comp_none.exr", "oei_multipart.0001.exr", "ph_venice_sunset_1k.hdr"}) {
    SCOPED_TRACE(name);
    Image in = operator_input_rgb(read_image((hdr / name).string()));
    if (double(black_pixels(in)) < 0.003 * double(in.pixel_count())) clip_darkest_to_black(in, 0.3);
    const std::size_t black = black_pixels(in);
    EXPECT_GT(double(black), 0.002 * double(in.pixel_count())) << "too few black pixels to test";
    const Window w = most_mixed_window(in);
    const Image window = crop(in, w);
    std::printf("[ measured ] %s: %.2f%% black pixels, exact paths on (%d,%d) %dx%d with %.1f%%\n", name,
                100.0 * double(black) / double(in.pixel_count()), w.x, w.y, w.width, w.height,
                100.0 * double(black_pixels(window)) / double(window.pixel_count()));
    for (const testing::OperatorPath& path : testing::every_operator_path())
      testing::expect_scale_invariant(path.exact ? window : in, path, path.exact ? 50 : 100);
  }
}

TEST(Pipeline, AssociatedAlphaIsUndoneForTheOperatorAndRedoneForExr) {
  Image in = Image::rgba(2, 1);
  // Pixel 0: half-covered grey of straight colour 0.5; pixel 1: light with no coverage (A = 0).
  float* p0 = in.pixel(0, 0);
  p0[0] = p0[1] = p0[2] = 0.25f, p0[3] = 0.5f;
  float* p1 = in.pixel(1, 0);
  p1[0] = p1[1] = p1[2] = 0.5f, p1[3] = 0.0f;
  DisplayEncodingParams linear;
  linear.encoding = DisplayEncoding::linear;
  const Image straight = tonemap_image(in, ToneOperator::reinhard, {}, linear, false);
  const Image associated = tonemap_image(in, ToneOperator::reinhard, {}, linear, true);
  // Both pixels have the same straight colour, so the operator maps them alike.
  EXPECT_FLOAT_EQ(straight.at(0, 0, 0), straight.at(1, 0, 0));
  EXPECT_FLOAT_EQ(straight.at(0, 0, 3), 0.5f);
  EXPECT_FLOAT_EQ(associated.at(0, 0, 0), straight.at(0, 0, 0) * 0.5f);
  EXPECT_FLOAT_EQ(associated.at(1, 0, 0), straight.at(1, 0, 0));  // A = 0: emission kept
}

TEST(Pipeline, OutputsNameEveryParameterAndTheVersion) {
  Image in = Image::rgb(4, 4);
  for (std::size_t i = 0; i < in.pixels.size(); ++i) in.pixels[i] = 0.01f * float(i + 1);
  in.attributes["compression"] = std::string("piz");  // the input's header must not leak out
  const Image out = tonemap_image(in, ToneOperator::reinhard, {}, kSrgb, false);
  for (const char* key : {"reinhard:key", "reinhard:Lwhite", "reinhard:logAverage",
                          "reinhard:lumWeights", "darkroom:version", "darkroom:operator"})
    EXPECT_TRUE(out.attributes.count(key)) << key;
  EXPECT_FALSE(out.attributes.count("compression"));
}

}  // namespace
}  // namespace darkroom
