// bench_rmse: the error of a render against a reference render, for tools/bench_sampler.sh and
// tools/chart_render.sh (a benchmark helper, not a test). Prints one line:
//   rmse <R,G,B RMSE> rel <rmse / mean of the reference> reported <rms of the image's own
//   stderr> ref_noise <rms stderr of the reference> mean <image mean> ref_mean <reference mean>
// IMAGE may be a plain EXR (Cycles': no moment2 channels); its `reported` is then n/a. A plain
// REF without REF2 has no error estimate: nothing is subtracted and ref_noise is n/a.
// The RMSE is corrected for the reference's own error: with a second reference REF2 of the same
// kind and another seed, MSE - MSE(REF, REF2) / 2 (their errors are independent, of equal size);
// without one, MSE - mean(var_ref / m), right for an independent reference only (under Sobol the
// variance over m overestimates a mean's error: renderer/sampler.h).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "common/error.h"
#include "renderer/merge/merge.h"

namespace darkroom {
namespace {

bool has_moments(const MergePart& part) {
  return part.image.channel_index(kMoment2Channels[0]) >= 0;
}

// Mean over pixels and R, G, B of var / n from the moment2 channels.
double mean_error_squared(const MergePart& part) {
  const Image& im = part.image;
  if (!has_moments(part)) fail("{} has no moment2 channels", part.header.name);
  const double n = double(part.header.info.samples);
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double m = im.at(x, y, im.channel_index(std::string(1, "RGB"[c])));
        const double m2 = im.at(x, y, im.channel_index(kMoment2Channels[c]));
        sum += n > 1 ? std::max(0.0, m2 - m * m) / (n - 1) : 0.0;
      }
  return sum / (3.0 * double(im.pixel_count()));
}

// Mean over pixels and R, G, B of (a - b)^2, and the mean of b.
std::pair<double, double> mean_squared_difference(const MergePart& pa, const MergePart& pb) {
  const Image& a = pa.image;
  const Image& b = pb.image;
  if (!(a.data_window == b.data_window))
    fail("{} and {} differ in size", pa.header.name, pb.header.name);
  double squared = 0, mean = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const std::string name(1, "RGB"[c]);
        const double d = a.at(x, y, a.channel_index(name)) - b.at(x, y, b.channel_index(name));
        squared += d * d;
        mean += b.at(x, y, b.channel_index(name));
      }
  const double count = 3.0 * double(a.pixel_count());
  return {squared / count, mean / count};
}

void run(const std::string& image_path, const std::string& reference_path,
         const std::string& second_reference_path) {
  const MergePart ours = load_part(image_path), ref = load_part(reference_path);
  const auto [mse, mean] = mean_squared_difference(ours, ref);
  const double image_mean = mean_squared_difference(ref, ours).second;
  const bool ref_noise_known = !second_reference_path.empty() || has_moments(ref);
  const double ref_noise =
      !second_reference_path.empty()
          ? mean_squared_difference(load_part(second_reference_path), ref).first / 2
          : ref_noise_known ? mean_error_squared(ref) : 0.0;
  const double rmse = std::sqrt(std::max(0.0, mse - ref_noise));
  const std::string reported =
      has_moments(ours) ? fmt::format("{:.6g}", std::sqrt(mean_error_squared(ours))) : "n/a";
  const std::string noise = ref_noise_known ? fmt::format("{:.6g}", std::sqrt(ref_noise)) : "n/a";
  fmt::print("rmse {:.6g} rel {:.6g} reported {} ref_noise {} mean {:.6g} ref_mean {:.6g}\n", rmse,
             rmse / mean, reported, noise, image_mean, mean);
}

}  // namespace
}  // namespace darkroom

int main(int argc, char** argv) {
  CLI::App app{"RMSE of IMAGE against REF (partial EXRs of ours, or plain EXRs), corrected for REF's noise"};
  std::string image, reference, second;
  app.add_option("image", image)->required();
  app.add_option("reference", reference)->required();
  app.add_option("second_reference", second,
                 "Same kind as REF, another seed: estimates REF's error");
  CLI11_PARSE(app, argc, argv);
  try {
    darkroom::run(image, reference, second);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_rmse: %s\n", e.what());
    return 1;
  }
}
