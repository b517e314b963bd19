// bench_rmse: the error of a render against a reference render, for tools/bench_sampler.sh (a
// benchmark helper, not a test). Prints one line:
//   rmse <R,G,B RMSE> rel <rmse / mean of the reference> reported <rms of the image's own
//   stderr> ref_noise <rms stderr of the reference>
// The RMSE is corrected for the reference's own error: with a second reference REF2 of the same
// kind and another seed, MSE - MSE(REF, REF2) / 2 (their errors are independent, of equal size);
// without one, MSE - mean(var_ref / m), right for an independent reference only (under Sobol the
// variance over m overestimates a mean's error: renderer/sampler.h).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <utility>

#include "common/error.h"
#include "renderer/merge/merge.h"

namespace darkroom {
namespace {

// Mean over pixels and R, G, B of var / n from the moment2 channels.
double mean_error_squared(const MergePart& part) {
  const Image& im = part.image;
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
  const double ref_noise =
      second_reference_path.empty()
          ? mean_error_squared(ref)
          : mean_squared_difference(load_part(second_reference_path), ref).first / 2;
  const double rmse = std::sqrt(std::max(0.0, mse - ref_noise));
  fmt::print("rmse {:.6g} rel {:.6g} reported {:.6g} ref_noise {:.6g}\n", rmse, rmse / mean,
             std::sqrt(mean_error_squared(ours)), std::sqrt(ref_noise));
}

}  // namespace
}  // namespace darkroom

int main(int argc, char** argv) {
  CLI::App app{"RMSE of IMAGE against REF (both partial EXRs of ours), corrected for REF's noise"};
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
