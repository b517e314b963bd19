// denoise_quality: the error of an image against a converged reference, for
// tools/chart_denoise.sh and the variance measurement of docs/denoise.md (a benchmark helper,
// not a test). Prints one line of "name value" pairs:
//   relmse   mean over pixels and R, G, B of (x - ref)^2 / (ref^2 + 0.01), with the reference's
//            own share of it subtracted (below)
//   ref_relmse  that share: the same mean of E[(ref - truth)^2] / (ref^2 + 0.01)
//   ssim     SSIM (Wang et al. 2004) of both after one tone curve: Reinhard 2002's global curve
//            L / (1 + L) at key 0.18 of the *reference's* log-average (the same curve for both),
//            then sRGB, 8 bits (tonemap/display_compare.h)
// The reference is the mean of REF and REF2, two renders of the same samples count under
// different seeds (independent errors of equal size): E[(ref - truth)^2] = E[(REF - REF2)^2] / 4.
//
// With --variance-check HALF_A HALF_B (two halves of IMAGE's samples; IMAGE their merge) it
// prints instead how well each estimate of the variance of IMAGE's mean predicts its real squared
// error against the reference, summed over pixels and R, G, B with relMSE's weights
// 1 / (ref^2 + 0.01) (so that, as in relMSE, a few bright emitter pixels do not decide it; ratio
// = estimated / measured, the reference's share subtracted from the measured):
//   halves   (A - B)^2 nA nB / (nA + nB)^2
//   moments  IMAGE's moment2: (moment2 - mean^2) / (n - 1)
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/error.h"
#include "common/image_io.h"
#include "renderer/merge/merge.h"
#include "tonemap/display_compare.h"

namespace darkroom {
namespace {

constexpr double kEpsilon = 0.01;  // relMSE's guard for black pixels

struct Rgb {
  const Image& image;
  int index[3];
  explicit Rgb(const Image& im) : image(im) {
    for (int c = 0; c < 3; ++c) {
      index[c] = im.channel_index(std::string(1, "RGB"[c]));
      if (index[c] < 0) fail("an image has no R, G, B channels");
    }
  }
  double at(int x, int y, int c) const { return image.at(x, y, index[c]); }
};

void check_size(const Image& a, const Image& b, const std::string& what) {
  if (a.width != b.width || a.height != b.height) fail("{}: another size than the reference", what);
}

Image tone_curve(const Rgb& in, double scale) {
  Image out(in.image.width, in.image.height, {"R", "G", "B"});
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double l = std::max(0.0, in.at(x, y, c)) * scale;
        const double d = l / (1 + l);
        out.at(x, y, c) = float(d <= 0.0031308 ? 12.92 * d : 1.055 * std::pow(d, 1 / 2.4) - 0.055);
      }
  return out;
}

int run(int argc, char** argv) {
  CLI::App app{"The error of an image against a converged reference (two seeds)"};
  std::string image_path, ref_path, ref2_path, half_a, half_b;
  app.add_option("image", image_path)->required();
  app.add_option("ref", ref_path)->required();
  app.add_option("ref2", ref2_path)->required();
  std::vector<std::string> halves;
  app.add_option("--variance-check", halves, "HALF_A HALF_B")->expected(2);
  CLI11_PARSE(app, argc, argv);

  const Image image_file = read_image(image_path, ReadOptions{"", "", true});
  const Image r1_file = read_image(ref_path, ReadOptions{"", "", true});
  const Image r2_file = read_image(ref2_path, ReadOptions{"", "", true});
  check_size(image_file, r1_file, image_path);
  check_size(r2_file, r1_file, ref2_path);
  const Rgb image(image_file), r1(r1_file), r2(r2_file);
  const int w = image_file.width, h = image_file.height;
  auto ref = [&](int x, int y, int c) { return 0.5 * (r1.at(x, y, c) + r2.at(x, y, c)); };
  auto ref_error2 = [&](int x, int y, int c) {
    const double d = r1.at(x, y, c) - r2.at(x, y, c);
    return d * d / 4;
  };

  if (!halves.empty()) {
    const MergePart a = load_part(halves[0]), b = load_part(halves[1]);
    const MergePart whole = load_part(image_path);
    const Rgb ra(a.image), rb(b.image);
    const double na = double(a.header.info.samples), nb = double(b.header.info.samples);
    const double n = double(whole.header.info.samples);
    int m2[3];
    for (int c = 0; c < 3; ++c) m2[c] = whole.image.channel_index(kMoment2Channels[c]);
    double measured = 0, by_halves = 0, by_moments = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          const double rv = ref(x, y, c), weight = 1 / (rv * rv + kEpsilon);
          const double e = image.at(x, y, c) - rv;
          measured += weight * (e * e - ref_error2(x, y, c));
          const double d = ra.at(x, y, c) - rb.at(x, y, c);
          by_halves += weight * d * d * na * nb / ((na + nb) * (na + nb));
          if (m2[c] >= 0) {
            const double mean = image.at(x, y, c);
            by_moments +=
                weight * std::max(0.0, whole.image.at(x, y, m2[c]) - mean * mean) / (n - 1);
          }
        }
    fmt::print("measured {:.6g} halves {:.6g} moments {:.6g} halves_ratio {:.4f} moments_ratio {:.4f}\n",
               measured, by_halves, by_moments, by_halves / measured, by_moments / measured);
    return 0;
  }

  double relmse = 0, ref_share = 0, log_sum = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double rv = ref(x, y, c), e = image.at(x, y, c) - rv;
        relmse += e * e / (rv * rv + kEpsilon);
        ref_share += ref_error2(x, y, c) / (rv * rv + kEpsilon);
      }
      const double lum = 0.27 * ref(x, y, 0) + 0.67 * ref(x, y, 1) + 0.06 * ref(x, y, 2);
      log_sum += std::log(1e-4 + std::max(lum, 0.0));
    }
  const double count = double(w) * h * 3;
  const double scale = 0.18 / std::exp(log_sum / (double(w) * h));
  Image ref_image(w, h, {"R", "G", "B"});
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) ref_image.at(x, y, c) = float(ref(x, y, c));
  const DisplayDifference d = compare_display(tone_curve(image, scale), tone_curve(Rgb(ref_image), scale));
  fmt::print("relmse {:.6g} ref_relmse {:.6g} ssim {:.5f}\n", (relmse - ref_share) / count,
             ref_share / count, d.ssim);
  return 0;
}

}  // namespace
}  // namespace darkroom

int main(int argc, char** argv) {
  try {
    return darkroom::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "denoise_quality: %s\n", e.what());
    return 1;
  }
}
