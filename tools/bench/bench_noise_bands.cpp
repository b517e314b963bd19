// bench_noise_bands: noise amplification per luminance band (tonemap/noise_bands.h) for every
// operator, on the synthetic probe and photographs with a camera sensor's noise added, and on a
// pair of renders (a converged one and a low-sample one). A benchmark figure, not a test: the
// tests pin a few of these numbers (tests/tonemap/noise_bands_test.cpp).
//
// Output: one block per source and operator, one tab-separated line per band:
//   <source> TAB <operator> TAB <band top, stops below max> TAB <pixels> TAB <level> TAB <code noise> TAB <gain>
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "common/image_io.h"
#include "tonemap/batch.h"
#include "tonemap/noise_bands.h"
#include "tonemap/tone_operators.h"

namespace {

using namespace darkroom;

struct NamedSettings {
  std::string name;
  ToneOperator op;
  OperatorSettings settings;
};

std::vector<NamedSettings> operators(const std::vector<double>& floors) {
  std::vector<NamedSettings> list;
  for (ToneOperator op : all_operators()) list.push_back({std::string(to_string(op)), op, {}});
  NamedSettings paper{"durand --paper", ToneOperator::durand, {}};
  paper.settings.durand = DurandParams::paper();
  list.push_back(paper);
  for (double floor : floors) {
    NamedSettings d{fmt::format("durand --base-floor {:g}", floor), ToneOperator::durand, {}};
    d.settings.durand.base_floor_stops = floor;
    list.push_back(d);
  }
  return list;
}

void report(const std::string& source, const Image& clean, const Image& noisy, double band_stops, int bands,
            const std::vector<double>& floors) {
  for (const NamedSettings& o : operators(floors)) {
    Image clean_out = clean, noisy_out = noisy;
    apply_operator(o.op, clean_out, o.settings);
    apply_operator(o.op, noisy_out, o.settings);
    for (const BandNoise& b : noise_by_band(clean, noisy, clean_out, noisy_out, band_stops, bands)) {
      if (b.pixels == 0) continue;
      fmt::print("{}\t{}\t{:g}\t{}\t{:.1f}\t{:.2f}\t{:.3f}\n", source, o.name, b.top_stops, b.pixels, b.level,
                 b.code_noise, b.gain);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"bench_noise_bands: per-band noise amplification (display level and 8-bit code noise) of every operator"};
  std::vector<std::string> photos;
  std::string clean_file, noisy_file;
  double floor_stops = 16, shot = 0.01, band_stops = 2;
  int bands = 12;
  std::vector<double> floors = {0};
  app.add_option("--photo", photos, "photograph(s) to add a sensor's noise to");
  app.add_option("--clean", clean_file, "converged render (with --noisy)");
  app.add_option("--noisy", noisy_file, "low-sample render of the same scene (with --clean)");
  app.add_option("--floor-stops", floor_stops, "the added sensor noise's read-noise floor, stops below the maximum")
      ->capture_default_str();
  app.add_option("--shot", shot, "the added shot noise, relative at the maximum")->capture_default_str();
  app.add_option("--band-stops", band_stops, "width of a band in stops")->capture_default_str();
  app.add_option("--bands", bands, "number of bands below the maximum")->capture_default_str();
  app.add_option("--durand-floors", floors, "durand --base-floor values to measure besides the default")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    fmt::print("# source\toperator\tband_top_stops\tpixels\tlevel_srgb\tcode_noise\tgain\n");
    fmt::print("# sensor noise: read floor {} stops below max, shot {} at max\n", floor_stops, shot);
    const Image probe = noise_band_probe();
    report("probe", probe, add_sensor_noise(probe, floor_stops, shot), band_stops, bands, floors);
    for (const std::string& photo : photos) {
      const Image clean = operator_input_rgb(read_image(photo));
      report(photo, clean, add_sensor_noise(clean, floor_stops, shot), band_stops, bands, floors);
    }
    if (!clean_file.empty() || !noisy_file.empty()) {
      if (clean_file.empty() || noisy_file.empty()) throw std::runtime_error("--clean and --noisy go together");
      report(noisy_file, operator_input_rgb(read_image(clean_file)), operator_input_rgb(read_image(noisy_file)),
             band_stops, bands, floors);
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_noise_bands: {}\n", e.what());
    return 1;
  }
}
