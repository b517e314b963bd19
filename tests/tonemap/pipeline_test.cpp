// The CLI's in-memory pipeline (tonemap_image) on real photographs: every shared HDR file, every
// operator; lossless variants agree; the report's radiance-scaling experiment.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "common/image_io.h"
#include "tests/support/test_support.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/batch.h"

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
      EXPECT_GT(lit, out.pixels.size() / 10) << "output mostly black";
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

// The largest difference, in 8-bit code values, between the outputs for `raw` and raw·scale.
int max_code_difference(const Image& raw, float scale, ToneOperator op,
                        const OperatorSettings& settings) {
  Image scaled = raw;
  for (float& v : scaled.pixels) v *= scale;
  const Image a = tonemap_file(raw, op, settings), b = tonemap_file(scaled, op, settings);
  int largest = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i)
    largest = std::max(largest,
                       std::abs(int(quantize_8bit(a.pixels[i])) - int(quantize_8bit(b.pixels[i]))));
  return largest;
}

// The report lit its bathroom at radiance 30, 300, 1000, 3000 and found the displayed images
// differ; a tone mapper whose parameters come from the image must not care about the scale.
TEST(PipelineOnSharedImages, ScalingTheRadianceChangesNoCodeValueByMoreThanOne) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  OperatorSettings automatic;
  automatic.reinhard.auto_estimate = true;
  for (const char* name : {"oei_Desk.exr", "ph_venice_sunset_1k.hdr", "exr_comp_none.exr"}) {
    SCOPED_TRACE(name);
    const Image raw = read_image((hdr / name).string());
    for (float scale : {10.0f, 100.0f, 1000.0f}) {
      SCOPED_TRACE(scale);
      EXPECT_LE(max_code_difference(raw, scale, ToneOperator::reinhard, {}), 1);
      EXPECT_LE(max_code_difference(raw, scale, ToneOperator::reinhard, automatic), 1);
      EXPECT_LE(max_code_difference(raw, scale, ToneOperator::drago, {}), 1);
      EXPECT_LE(max_code_difference(raw, scale, ToneOperator::durand, {}), 1);
    }
  }
}

// Reinhard's local operator, whose eq. 8 the band makes continuous (reinhard_local.h): read as
// they are and as plain RGB. As read, Desk and comp_none are RGBA, and scaling colour and alpha
// together leaves the straight colour the operator sees unchanged to an ulp; their RGB forms
// are what a brighter exposure really looks like. With the paper's hard threshold (β = 0) those
// changed up to 10 samples by 2 to 4 codes (Desk) and 6 by up to 7 (comp_none): a float rounding
// moved |V| across ε and the pixel to another scale. Measured with the band: at most 1.
TEST(PipelineOnSharedImages, ReinhardLocalScalingChangesNoCodeValueByMoreThanOne) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  for (const char* name : {"oei_Desk.exr", "ph_venice_sunset_1k.hdr", "exr_comp_none.exr"}) {
    SCOPED_TRACE(name);
    const Image raw = read_image((hdr / name).string());
    for (bool rgb : {false, true}) {
      SCOPED_TRACE(rgb ? "plain RGB" : "as read");
      const Image in = rgb ? operator_input_rgb(raw) : raw;
      for (float scale : {10.0f, 100.0f, 1000.0f}) {
        SCOPED_TRACE(scale);
        EXPECT_LE(max_code_difference(in, scale, ToneOperator::reinhard_local, {}), 1);
      }
    }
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
