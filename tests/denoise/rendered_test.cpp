// denoise on rendered scenes (label slow): four parts of 16 (or 4) samples with the albedo and normal
// AOVs at 128^2, against a two-seed reference of 2 x 256 samples; relMSE as tools/chart_denoise.sh
// states it, mean((x - ref)^2 / (ref^2 + 0.01)) over pixels and R, G, B. The chart's figures at
// 128^2 (a reference of 4096 samples) are in docs/denoise.md; these bounds guard them.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "common/image_io.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class DenoiseRendered : public TempDirTest {
 protected:
  // The scene's relMSE raw and denoised, at `spp` samples per pixel (four parts).
  std::pair<double, double> measure(const std::string& scene, int spp = 16) {
    const std::string file = std::string(DARKROOM_SOURCE_DIR) + "/scenes/" + scene;
    std::string log, parts;
    for (int i = 0; i < 4; ++i) {
      const std::string part = path(fmt::format("p{}.exr", i));
      EXPECT_EQ(run_command(fmt::format("{} {} -D res=128 --sample-offset {} --spp {} "
                                        "--aov albedo,normal --threads 2 -q -o {}",
                                        bin_path("render"), file, spp / 4 * i, spp / 4, part),
                            &log),
                0)
          << log;
      parts += " " + part;
    }
    for (int seed : {1000, 1001})
      EXPECT_EQ(run_command(fmt::format("{} {} -D res=128 --seed {} --spp 256 "
                                        "--threads 2 -q -o {}",
                                        bin_path("render"), file, seed, path(fmt::format("ref{}.exr", seed))),
                            &log),
                0)
          << log;
    EXPECT_EQ(run_command(fmt::format("{}{} -o {}", bin_path("exrmerge"), parts, path("raw.exr")), &log), 0)
        << log;
    EXPECT_EQ(run_command(fmt::format("{}{} -o {} -q", bin_path("denoise"), parts, path("clean.exr")), &log), 0)
        << log;
    const Image raw = read_image(path("raw.exr")), clean = read_image(path("clean.exr"));
    const Image r1 = read_image(path("ref1000.exr")), r2 = read_image(path("ref1001.exr"));
    double raw_sum = 0, clean_sum = 0, ref_share = 0;
    for (int y = 0; y < raw.height; ++y)
      for (int x = 0; x < raw.width; ++x)
        for (int c = 0; c < 3; ++c) {
          const double ref = 0.5 * (r1.at(x, y, c) + r2.at(x, y, c)), w = 1 / (ref * ref + 0.01);
          raw_sum += w * std::pow(raw.at(x, y, c) - ref, 2);
          clean_sum += w * std::pow(clean.at(x, y, c) - ref, 2);
          ref_share += w * std::pow(r1.at(x, y, c) - r2.at(x, y, c), 2) / 4;
        }
    const double n = 3.0 * raw.width * raw.height;
    const double raw_relmse = (raw_sum - ref_share) / n, clean_relmse = (clean_sum - ref_share) / n;
    std::printf("[ measured ] %s 128x128, %d spp: relMSE raw %.5g, denoised %.5g (%.2fx), reference's share %.2g\n",
                scene.c_str(), spp, raw_relmse, clean_relmse, raw_relmse / clean_relmse, ref_share / n);
    return {raw_relmse, clean_relmse};
  }
};

TEST_F(DenoiseRendered, CornellBoxGainsAtSixteenSamples) {
  const auto [raw, clean] = measure("cornell_box.xml");
  // Measured: 5.06x (the chart's reference: 5.2x).
  EXPECT_LT(clean, raw / 3);
}

TEST_F(DenoiseRendered, GlossyHighlightsAreNotMadeWorse) {
  // veach_mis's glossy plates: the features explain nothing of the lights' reflections.
  const auto [raw, clean] = measure("veach_mis.xml");
  // Measured: 1.26x (the chart's reference: 1.27x); what little there is, kept.
  EXPECT_LT(clean, raw / 1.15);
}

TEST_F(DenoiseRendered, GlossyHighlightsAtFourSamplesAreNotMadeWorse) {
  // Two samples per half: each glossy reflection of a small light is a scatter of spikes, 10^5
  // times their neighbours' variance; pooled as they are, their errors made a blur win all
  // around them (2.9 times the raw error before the error scale of nfor.h).
  const auto [raw, clean] = measure("veach_mis.xml", 4);
  // Measured: 1.23x (the chart's reference: 1.23x).
  EXPECT_LT(clean, raw);
}

}  // namespace
}  // namespace darkroom::testing
