// The report's radiance experiment on a render of ours: the Cornell box of scenes/, whose open
// front shows the black void around the box, tone-mapped at ×10 … ×1000 and ×0.001 by every
// operator on its fast and exact paths (tests/tonemap/scale_check.h; the synthetic and photograph
// cases are in tests/tonemap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "renderer/render.h"
#include "renderer/scene/scene_parser.h"
#include "tests/tonemap/scale_check.h"
#include "tonemap/noise_bands.h"

namespace darkroom {
namespace {

// The Cornell box of scenes/ at `res`² and `spp` samples, as plain RGB.
Image cornell_box(int res, int spp, std::uint32_t seed) {
  const Scene scene = load_scene(DARKROOM_SOURCE_DIR "/scenes/cornell_box.xml",
                                 {{"res", std::to_string(res)}, {"spp", std::to_string(spp)}});
  RenderSettings settings;
  settings.seed = seed;
  const Image rendered = render_scene(scene, settings).image;  // R, G, B, then the moments
  Image rgb = Image::rgb(rendered.width, rendered.height);
  for (std::size_t i = 0; i < rgb.pixel_count(); ++i)
    std::copy_n(rendered.pixels.data() + i * rendered.channels, 3, rgb.pixels.data() + 3 * i);
  return rgb;
}

TEST(RenderedScaleConsistency, CornellBoxWithItsBlackBackground) {
  const Image rgb = cornell_box(96, 16, 1);
  const double fraction = double(testing::black_pixels(rgb)) / double(rgb.pixel_count());
  std::printf("[ measured ] Cornell box 96x96, 16 spp: %.1f%% black pixels\n", 100 * fraction);
  EXPECT_GT(fraction, 0.02) << "the render has too few black pixels to test";
  for (const testing::OperatorPath& path : testing::every_operator_path())
    testing::expect_scale_invariant(rgb, path, 100);
}

// Noise per luminance band (tonemap/noise_bands.h) of a render at a low sample count (4 spp)
// against a converged one (256 spp): every operator. The global operators keep the shadows
// 10-20 stops below the light dark, and their noise with them; Durand's base compression lifts
// them to mid-grey with their full relative noise (the paper's mapping, DurandParams::paper());
// the default's range from the base's percentiles and its smoothing of lifted noise show them
// darker and less noisy than the paper's.
TEST(RenderedNoiseBands, LowSampleShadowsStayDarkUnderTheGlobalOperators) {
  const Image converged = cornell_box(64, 256, 7), noisy = cornell_box(64, 4, 1);
  std::vector<std::vector<BandNoise>> bands;
  for (ToneOperator op : all_operators()) {
    Image a = converged, b = noisy;
    apply_operator(op, a, {});
    apply_operator(op, b, {});
    bands.push_back(noise_by_band(converged, noisy, a, b));
  }
  const auto& ops = all_operators();
  for (int band = 0; band < 10; ++band) {
    std::printf("[ measured ] band %2d-%2d stops:", 2 * band, 2 * band + 2);
    for (std::size_t o = 0; o < ops.size(); ++o)
      std::printf("  %s %5.1f/%5.1f", std::string(to_string(ops[o])).c_str(), bands[o][band].level,
                  bands[o][band].code_noise);
    std::printf("\n");
  }
  auto index = [&](ToneOperator op) { return std::size_t(std::find(ops.begin(), ops.end(), op) - ops.begin()); };
  const auto& reinhard = bands[index(ToneOperator::reinhard)];
  const auto& drago = bands[index(ToneOperator::drago)];
  const auto& durand = bands[index(ToneOperator::durand)];
  OperatorSettings paper_settings;
  paper_settings.durand = DurandParams::paper();
  Image a = converged, b = noisy;
  apply_operator(ToneOperator::durand, a, paper_settings);
  apply_operator(ToneOperator::durand, b, paper_settings);
  const std::vector<BandNoise> paper = noise_by_band(converged, noisy, a, b);
  for (int band = 5; band < 9; ++band) {
    if (reinhard[band].pixels < 20) continue;
    std::printf("[ measured ] band %d: durand --paper %5.1f/%5.1f\n", band, paper[band].level,
                paper[band].code_noise);
    EXPECT_LT(reinhard[band].code_noise, 40) << "band " << band;
    EXPECT_LT(drago[band].code_noise, 45) << "band " << band;
    EXPECT_GT(paper[band].code_noise, 1.5 * reinhard[band].code_noise) << "band " << band;
    EXPECT_GT(paper[band].level, 2 * reinhard[band].level) << "band " << band;
    EXPECT_LT(durand[band].code_noise, paper[band].code_noise) << "band " << band;
  }
}

}  // namespace
}  // namespace darkroom
