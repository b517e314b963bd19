// The report's findings, pinned on a small fast version of its experiment:
// scenes/bathroom.xml at 80 x 60 pixels and 16 samples (two halves of 8), its window light at
// radiance 30, 300, 1000 and 3000 while sky and sun stay as they are, every operator applied
// (tonemap/radiance_series.h). The full-size run is tools/radiance_experiment.sh.
#include <fmt/core.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "renderer/render.h"
#include "renderer/scene/scene_parser.h"
#include "tonemap/radiance_series.h"

namespace darkroom {
namespace {

Image render_bathroom(double radiance, std::int64_t first_sample, std::int64_t samples) {
  const Scene scene = load_scene(DARKROOM_SOURCE_DIR "/scenes/bathroom.xml",
                                 {{"radiance", fmt::format("{}", radiance)},
                                  {"res", "80"},
                                  {"height", "60"}});
  RenderSettings settings;
  settings.spp = samples;
  settings.sample_offset = first_sample;
  return render_scene(scene, settings).image;
}

// One row's figures: the largest step's mean code change and the smallest step's SSIM.
struct RowFigures {
  double worst_mean_codes = 0, worst_ssim = 1, mean_noise_gain = 0;
};

TEST(RadianceExperiment, WhichOperatorsStayConsistentAcrossTheRadiances) {
  std::vector<SeriesRender> series;
  for (double radiance : {30.0, 300.0, 1000.0, 3000.0}) {
    SeriesRender r;
    r.radiance = radiance;
    r.half_a = render_bathroom(radiance, 0, 8);
    r.half_b = render_bathroom(radiance, 8, 8);
    r.full = render_bathroom(radiance, 0, 16);
    series.push_back(std::move(r));
  }
  std::map<std::string, RowFigures> rows;
  // The report's Durand is the paper's mapping (the default's base range from percentiles follows
  // the window's light: its largest step measured 20.7 codes here, docs/tonemap.md).
  OperatorSettings settings;
  settings.durand = DurandParams::paper();
  for (const OperatorSeries& row : run_radiance_series(series, settings)) {
    RowFigures& f = rows[row.name];
    for (const DisplayDifference& d : row.steps) {
      f.worst_mean_codes = std::max(f.worst_mean_codes, d.mean_codes);
      f.worst_ssim = std::min(f.worst_ssim, d.ssim);
    }
    for (const HalvesNoise& n : row.noise) f.mean_noise_gain += n.gain / double(row.noise.size());
    std::printf("[ measured ] %-15s largest step %6.2f codes, lowest SSIM %.4f, noise gain %.3f\n",
                row.name.c_str(), f.worst_mean_codes, f.worst_ssim, f.mean_noise_gain);
  }
  // Raw, the four operators and the three view transforms. The view transforms estimate no key,
  // so the window light moves them as it moves the raw render (measured: agx 58.6, pbr-neutral
  // 53.7, aces 68.8 codes at the worst step); they are not held to the operators' bounds below.
  ASSERT_EQ(rows.size(), 8u);
  // Measured here (this size, these samples, the light choice of renderer/lights.cpp): raw 53.0
  // codes / SSIM 0.27 at its worst step; every operator 9.1-13.4 codes / SSIM 0.90-0.91; noise
  // gains durand 0.50, drago 0.74, reinhard 0.89, reinhard-local 0.99 (with the light choice by
  // power across all lights, before: raw 54.8 / 0.20, operators 14-17 codes / SSIM 0.73-0.74).
  // The bounds leave room for small changes, not for another finding.
  // The raw render changes most: the window light x10 moves it by tens of codes.
  EXPECT_GT(rows["raw"].worst_mean_codes, 40);
  EXPECT_LT(rows["raw"].worst_ssim, 0.4);
  // Every operator absorbs most of it, none all of it: only the window light changes, sky and sun
  // stay, so the picture's light really changes and no operator can be invariant here (a pure
  // scale changes none of them by more than a code: tests/tonemap/scale_consistency_test.cpp).
  for (const char* op : {"reinhard", "reinhard-local", "durand", "drago"}) {
    EXPECT_LT(rows[op].worst_mean_codes, 0.5 * rows["raw"].worst_mean_codes) << op;
    EXPECT_LT(rows[op].worst_mean_codes, 25) << op;
    EXPECT_GT(rows[op].worst_mean_codes, 5) << op;
    EXPECT_GT(rows[op].worst_ssim, 0.6) << op;
  }
  // The report found Durand and the logarithmic map the most consistent; here the four are within
  // 4.3 codes of one another at their worst step (Durand least, reinhard-local most).
  double lowest = 1e9, highest = 0;
  for (const char* op : {"reinhard", "reinhard-local", "durand", "drago"}) {
    lowest = std::min(lowest, rows[op].worst_mean_codes);
    highest = std::max(highest, rows[op].worst_mean_codes);
  }
  EXPECT_LT(highest - lowest, 6);
  // Render noise passed on: Drago's map less than either Reinhard operator (also at full size,
  // where Drago passes on the least of all: 0.67-0.70 against Durand's 0.80-0.84; at this size
  // Durand's bilateral base smooths more of the image and passes on less); no operator amplifies
  // it (gain < 1.1), where the report called Drago's map not robust to noise.
  EXPECT_LT(rows["drago"].mean_noise_gain, rows["reinhard"].mean_noise_gain);
  EXPECT_LT(rows["drago"].mean_noise_gain, rows["reinhard-local"].mean_noise_gain);
  for (const auto& [name, f] : rows) EXPECT_LT(f.mean_noise_gain, 1.1) << name;
}

}  // namespace
}  // namespace darkroom
