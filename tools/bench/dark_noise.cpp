// dark_noise: how noisy a tone-mapped picture is where its input is darkest. For an HDR input and
// 8-bit outputs of it (any tool's), over the darkest `--fraction` of the input's pixels:
// dark_band_noise (tonemap/noise_bands.h), the mean code of R, G and B and the rms high-pass of
// the codes — each code minus the mean of its 3×3 neighbourhood. A picture that lifts a noisy wall
// to mid grey shows it here as a high figure; a clean dark background as a low one. A benchmark
// figure (tools/dark_noise.sh prints it for every operator, ours and the peers'), not a test.
//
// The SNR: render_snr from --reference and --spp, else local_snr (tonemap/noise_bands.h).
// With --against B.png: also, over the pixels whose signal is at least ten times its noise, how many there
// are, the largest 8-bit code by which each output differs from B there, and how many of them
// differ by more than 2 codes.
//
// Output: one tab-separated line per output file: <file> TAB <pixels> TAB <level> TAB <noise> TAB
// <fraction of those pixels whose SNR >= 10>
// [TAB <pixels of SNR >= 10> TAB <largest code change there> TAB <pixels changed by more than 2>]
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <exception>
#include <numeric>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/image_io.h"
#include "tonemap/noise_bands.h"

namespace {

using namespace darkroom;

// The image's R, G, B as a plain float image, as every tool can read it: alpha dropped (the
// colour stays associated: the light, as a reader that ignores alpha sees it), NaN and ±Inf as 0,
// negatives as 0. Y-only and luminance-chroma files come out as read_image gives them.
Image plain_rgb(const Image& image) {
  Image rgb = Image::rgb(image.width, image.height);
  for (std::size_t i = 0; i < image.pixel_count(); ++i)
    for (int k = 0; k < 3; ++k) {
      const float v = image.pixels[i * std::size_t(image.channels) + std::size_t(k)];
      rgb.pixels[i * 3 + std::size_t(k)] = std::isfinite(v) && v > 0 ? v : 0.0f;
    }
  return rgb;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "dark_noise: mean code and high-pass code noise of 8-bit outputs over the darkest "
      "pixels of their HDR input"};
  std::string hdr_file, write_rgb, against, reference;
  int spp = 0;
  std::vector<std::string> outputs;
  double fraction = 0.1;
  app.add_option("--hdr", hdr_file, "the HDR input the outputs were made from")->required();
  app.add_option("--fraction", fraction, "the darkest fraction of the input's pixels")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1.0));
  app.add_option("--write-rgb", write_rgb,
                 "instead: write the input's R, G, B as a float EXR (alpha dropped, NaN, Inf and "
                 "negatives as 0), the same pixels for every tool to read");
  app.add_option("--against", against,
                 "an 8-bit picture of the same input (the same operator without a remedy): the "
                 "largest code change where the SNR is >= 10");
  app.add_option("--reference", reference,
                 "a converged render of the input's scene (R, G, B, moment2.*): the SNR of an "
                 "--spp-sample render, instead of the local estimate");
  app.add_option("--spp", spp, "the input's samples per pixel, with --reference")
      ->check(CLI::PositiveNumber);
  app.add_option("outputs", outputs, "8-bit outputs (PNG, TIFF, JPEG) of the same size, RGB");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (!write_rgb.empty()) {
      write_image(write_rgb, plain_rgb(read_image(hdr_file)));
      return 0;
    }
    if (outputs.empty()) fail("name the outputs to measure (or --write-rgb)");
    if (!reference.empty() && spp == 0) fail("--reference needs --spp (the input's samples)");
    const Image hdr = plain_rgb(read_image(hdr_file));
    ReadOptions all;
    all.all_channels = true;
    const std::vector<float> snr =
        reference.empty() ? local_snr(hdr) : render_snr(read_image(reference, all), spp);
    Image base;
    if (!against.empty()) base = read_image(against);
    for (const std::string& file : outputs) {
      const Image ldr = read_image(file);
      const DarkBandNoise d = dark_band_noise(hdr, ldr, fraction, &snr);
      fmt::print("{}\t{}\t{:.1f}\t{:.2f}\t{:.3f}", file, d.pixels, d.level, d.noise,
                 d.snr10_fraction);
      if (!against.empty()) {
        const CodeChange change = largest_code_change(ldr, base, snr);
        fmt::print("\t{}\t{}\t{}", change.pixels, change.largest, change.over_two);
      }
      fmt::print("\n");
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "dark_noise: {}\n", e.what());
    return 1;
  }
  return 0;
}
