// denoise end to end: real files, exit codes, the one-line messages users see.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "common/image_io.h"
#include "renderer/denoise/denoise.h"
#include "tests/denoise/denoise_fixtures.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

namespace fs = std::filesystem;

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "in: " << (text)

class DenoiseCli : public TempDirTest {
 protected:
  SyntheticRender render{checkerboard(6), 40, 32};

  // Writes parts of [0, samples) in `count` even ranges; returns their paths, space-separated.
  std::string write_parts(std::int64_t samples, int count, const std::string& stem = "p") {
    std::string list;
    for (int i = 0; i < count; ++i) {
      const std::string file = path(fmt::format("{}{}.exr", stem, i));
      write_image(file, render.part(samples * i / count, samples * (i + 1) / count));
      list += " " + file;
    }
    return list;
  }
  int denoise(const std::string& arguments, std::string* output) {
    return run_command(bin_path("denoise") + " " + arguments, output);
  }
};

TEST_F(DenoiseCli, DenoisesPartsIntoAFloatExrWithTheirHeader) {
  const std::string parts = write_parts(16, 4), out = path("clean.exr");
  std::string output;
  ASSERT_EQ(denoise(parts + " -o " + out + " -v", &output), 0) << output;
  EXPECT_CONTAINS(output, "half A: 8 samples (0-8) from");
  EXPECT_CONTAINS(output, "half B: 8 samples (8-16) from");
  EXPECT_CONTAINS(output, "features: albedo,normal");
  EXPECT_CONTAINS(output, "time regression: ");
  EXPECT_CONTAINS(output, "time total: ");
  const Image image = read_image(out, ReadOptions{"", "", true});
  EXPECT_EQ(image.channel_names, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(std::get<int>(image.attributes.at("darkroom:samples")), 16);
  EXPECT_EQ(std::get<std::string>(image.attributes.at("darkroom:sceneHash")), "5ca1ab1e");
  EXPECT_CONTAINS(std::get<std::string>(image.attributes.at(denoise::kDenoiserAttribute)), "NFOR");
  EXPECT_CONTAINS(std::get<std::string>(image.attributes.at(denoise::kDenoiseParamsAttribute)),
                  fmt::format("window {}, patch {}, bandwidths 1,2",
                              denoise::DenoiseParams{}.nfor.regression.window_radius,
                              denoise::DenoiseParams{}.nfor.regression.patch_radius));
  // Written through a temporary file: nothing else is left in the folder.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir())) files += entry.is_regular_file();
  EXPECT_EQ(files, 5);
}

TEST_F(DenoiseCli, SameFileForAnyThreadCount) {
  const std::string parts = write_parts(8, 2);
  std::string output;
  ASSERT_EQ(denoise(parts + " -o " + path("one.exr") + " --threads 1", &output), 0) << output;
  ASSERT_EQ(denoise(parts + " -o " + path("two.exr") + " --threads 2", &output), 0) << output;
  const Image one = read_image(path("one.exr")), two = read_image(path("two.exr"));
  EXPECT_TRUE(std::equal(one.pixels.begin(), one.pixels.end(), two.pixels.begin()));
}

TEST_F(DenoiseCli, RefusesAsExrmergeDoes) {
  const std::string a = path("a.exr"), b = path("b.exr");
  write_image(a, render.part(0, 8));
  write_image(b, render.part(4, 12));
  std::string merge_output, denoise_output;
  EXPECT_EQ(run_command(bin_path("exrmerge") + " " + a + " " + b + " -o " + path("m.exr"),
                        &merge_output),
            1);
  EXPECT_EQ(denoise(a + " " + b + " -o " + path("d.exr"), &denoise_output), 1);
  // The same line, under each program's name.
  const std::string why = merge_output.substr(merge_output.find("error: "));
  EXPECT_EQ(denoise_output, "denoise: " + why);
  EXPECT_CONTAINS(why, "both hold samples 4-8");
}

TEST_F(DenoiseCli, OneImageNeedsItsMoments) {
  Image plain = render.part(0, 16);
  Image rgb(plain.width, plain.height, {"R", "G", "B"});
  for (int y = 0; y < plain.height; ++y)
    for (int x = 0; x < plain.width; ++x)
      for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = plain.at(x, y, c);
  rgb.attributes = plain.attributes;
  write_image(path("rgb.exr"), rgb);
  std::string output;
  EXPECT_EQ(denoise(path("rgb.exr") + " -o " + path("out.exr"), &output), 1);
  EXPECT_CONTAINS(output, "rgb.exr: one image without moment2.R/G/B channels");
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  EXPECT_FALSE(fs::exists(path("out.exr")));
}

TEST_F(DenoiseCli, OneSobolImageIsRefused) {
  // Its moments overstate the noise of a stratified mean: only parts can show it.
  render.sampler = "sobol";
  write_image(path("merged.exr"), render.part(0, 32));
  std::string output;
  EXPECT_EQ(denoise(path("merged.exr") + " -o " + path("out.exr"), &output), 1);
  EXPECT_CONTAINS(output, "merged.exr: one sobol render: its moment2 channels overstate its noise");
  // The same samples from an independent sampler are denoised from their moments.
  render.sampler = "independent";
  write_image(path("merged.exr"), render.part(0, 32));
  ASSERT_EQ(denoise(path("merged.exr") + " -o " + path("out.exr") + " -v", &output), 0) << output;
  EXPECT_CONTAINS(output, "one image of 32 samples: noise from its moment2 channels");
}

// The halves by default; the moments of independent parts are their noise, sobol parts'
// moments are refused (docs/denoise.md#the-noise-estimate).
TEST_F(DenoiseCli, SobolMomentsAreRefused) {
  std::string output;
  std::string parts = write_parts(16, 2);
  ASSERT_EQ(denoise(parts + " -o " + path("i.exr") + " -v", &output), 0) << output;
  EXPECT_CONTAINS(output, "variance: halves");
  ASSERT_EQ(denoise(parts + " -o " + path("im.exr") + " --variance moments -v", &output), 0)
      << output;
  EXPECT_CONTAINS(output, "variance: moments");
  render.sampler = "sobol";
  parts = write_parts(16, 2, "s");
  EXPECT_EQ(denoise(parts + " -o " + path("m.exr") + " --variance moments", &output), 1);
  EXPECT_CONTAINS(output, "--variance moments: the parts are sobol renders, whose moment2 "
                          "channels overstate their noise");
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  ASSERT_EQ(denoise(parts + " -o " + path("sm.exr") + " --variance scaled-moments -v", &output), 0)
      << output;
  EXPECT_CONTAINS(output, "variance: scaled-moments");
}

TEST_F(DenoiseCli, BadOptionsAreOneLine) {
  const std::string parts = write_parts(8, 2);
  struct Case {
    std::string arguments, message;
  };
  const Case cases[] = {
      {"-o " + path("out.png"), "the denoised image must be an .exr"},
      {"-o " + path("p0.exr"), "refusing to write the output over the input"},
      {"-o " + path("o.exr") + " --bandwidths 0.5,x", "--bandwidths 0.5,x: 'x' is not a number"},
      {"-o " + path("o.exr") + " --bandwidths 0", "is not in (0, 100]"},
      {"-o " + path("o.exr") + " --features albedo,depth", "'depth' is not albedo or normal"},
      {"-o " + path("o.exr") + " --variance guess", "--variance guess: must be halves"},
      {"-o " + path("o.exr") + " --window 0", "--window"},
  };
  for (const Case& c : cases) {
    std::string output;
    EXPECT_NE(denoise(parts + " " + c.arguments, &output), 0) << c.arguments;
    EXPECT_CONTAINS(output, c.message);
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  }
}

TEST_F(DenoiseCli, MissingFeaturesAreNamed) {
  render.aovs = false;
  const std::string parts = write_parts(8, 2);
  std::string output;
  ASSERT_EQ(denoise(parts + " -o " + path("o.exr"), &output), 0) << output;
  EXPECT_CONTAINS(output, "warning: no albedo, normal channels: denoising with no features");
}

TEST_F(DenoiseCli, ImageSmallerThanTheWindow) {
  render.width = 3;
  render.height = 2;
  const std::string parts = write_parts(8, 2);
  std::string output;
  ASSERT_EQ(denoise(parts + " -o " + path("o.exr"), &output), 0) << output;
  const Image image = read_image(path("o.exr"));
  for (float v : image.pixels) EXPECT_TRUE(std::isfinite(v));
}

TEST_F(DenoiseCli, ExrmergeRefusesADenoisedImage) {
  const std::string parts = write_parts(8, 2);
  std::string output;
  ASSERT_EQ(denoise(parts + " -o " + path("d.exr"), &output), 0) << output;
  EXPECT_EQ(run_command(bin_path("exrmerge") + " " + path("d.exr") + " -o " + path("m.exr"),
                        &output),
            1);
  EXPECT_CONTAINS(output, "d.exr: a denoised image");
}

}  // namespace
}  // namespace darkroom::testing
