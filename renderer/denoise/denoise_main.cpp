// denoise: partial renders -> a denoised float EXR (renderer/denoise/denoise.h). Parses options,
// reads and checks the parts with exrmerge's code, runs the library, writes the result; every
// failure is one line on stderr and a non-zero exit.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/allocator.h"
#include "common/error.h"
#include "common/image_io.h"
#include "common/version.h"
#include "renderer/denoise/denoise.h"
#include "renderer/denoise/denoise_input.h"

namespace darkroom::denoise {
namespace {

struct Args {
  std::vector<std::string> inputs;
  std::string output;
  InputOptions input;
  DenoiseParams params;
  std::string bandwidths = "1,2";
  std::string features = "albedo,normal";
  std::string variance = "halves";
  std::string on_bad_part = "fail";
  int threads = 0;
  bool verbose = false, quiet = false;
};

void warn(const std::string& line) { fmt::print(stderr, "denoise: warning: {}\n", line); }

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    items.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

std::vector<float> parse_bandwidths(const std::string& text) {
  std::vector<float> out;
  for (const std::string& item : split_list(text)) {
    float value = 0;
    try {
      std::size_t used = 0;
      value = std::stof(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      fail("--bandwidths {}: '{}' is not a number", text, item);
    }
    if (!(value > 0 && value <= 100)) fail("--bandwidths {}: {} is not in (0, 100]", text, value);
    out.push_back(value);
  }
  if (out.size() > std::size_t(kMaxBandwidths))
    fail("--bandwidths {}: at most {} bandwidths", text, kMaxBandwidths);
  return out;
}

// A bar on stderr for runs that last (shown from the first second on), redrawn per percent.
struct ProgressBar {
  bool enabled = false;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  int shown = -1;
  void operator()(double fraction) {
    if (!enabled) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int percent = int(100 * fraction);
    if (elapsed < 1.0 || percent == shown) return;
    shown = percent;
    std::fprintf(stderr, "\r[%-40s] %3d%%  %.1fs", std::string(std::size_t(40 * fraction), '#').c_str(),
                 percent, elapsed);
    if (fraction >= 1.0) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }
};

void print_report(const Args& args, const DenoiseInput& input, const DenoiseReport& report) {
  if (input.halves) {
    for (int i = 0; i < 2; ++i) {
      const Half& h = (*input.halves)[i];
      fmt::print("half {}: {} samples ({}) from {}\n", "AB"[i], h.samples,
                 h.ranges.empty() ? "no ranges" : format_ranges(h.ranges), fmt::join(h.parts, ", "));
    }
    if (input.split_by_seed) fmt::print("halves split by seed\n");
    fmt::print("variance: {}\n", variance_estimate_name(args.params.variance));
  } else {
    fmt::print("one image of {} samples: noise from its moment2 channels\n",
               input.merged.report.total_samples);
  }
  fmt::print("features: {}\n",
             report.features_used.empty() ? "none" : fmt::format("{}", fmt::join(report.features_used, ",")));
  fmt::print("pixels: {} NaN/infinity left out by the merge, {} negative, {} without samples in a "
             "half, {} outliers kept at their pixel, {} unusable (written raw); {} output values "
             "below 0 set to 0, {} held within --raw-bound of the raw pixel\n",
             report.nonfinite_pixels, report.negative_pixels, report.empty_pixels,
             report.outliers, report.unusable_pixels, report.clamped_values,
             report.bounded_values);
  if (!report.chosen.empty()) {
    std::vector<std::string> names;
    if (args.params.nfor.raw_candidate) names.push_back("raw");
    for (float k : args.params.nfor.regression.bandwidths) names.push_back(fmt::format("k={}", k));
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < report.chosen.size() && i < names.size(); ++i)
      parts.push_back(fmt::format("{} {:.1f}%", names[i], 100 * report.chosen[i]));
    fmt::print("selection: {}\n", fmt::join(parts, ", "));
  }
  double total = 0;
  for (const StageTime& t : report.times) {
    fmt::print("time {}: {:.3f} s\n", t.stage, t.seconds);
    total += t.seconds;
  }
  fmt::print("time total: {:.3f} s\n", total);
}

void run(Args& args) {
  if (!has_exr_extension(args.output))
    fail("-o {}: the denoised image must be an .exr (float32)", args.output);
  check_input_files(args.inputs, args.output);
  args.params.nfor.regression.bandwidths = parse_bandwidths(args.bandwidths);
  args.params.features.clear();
  if (!args.features.empty() && args.features != "none")
    args.params.features = split_list(args.features);
  const auto variance = parse_variance_estimate(args.variance);
  if (!variance)
    fail("--variance {}: must be halves, moments or scaled-moments", args.variance);
  args.params.variance = *variance;
  args.input.on_bad_part = args.on_bad_part == "skip" ? BadPartPolicy::Skip : BadPartPolicy::Fail;

  const auto start = std::chrono::steady_clock::now();
  DenoiseInput input = load_denoise_input(args.inputs, args.input, warn);
  const double read_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ProgressBar bar;
  bar.enabled = !args.quiet && isatty(fileno(stderr));
  bar.start = start;
  DenoiseOutput out = denoise(input, args.params, [&](double f) { bar(f); });
  if (!out.report.features_missing.empty())
    warn(fmt::format("no {} channels: denoising with {}", fmt::join(out.report.features_missing, ", "),
                     out.report.features_used.empty()
                         ? "no features"
                         : fmt::format("{} only", fmt::join(out.report.features_used, ","))));
  if (out.report.negative_pixels + out.report.unusable_pixels > 0)
    warn(fmt::format("{} half pixels with a negative or non-finite colour: kept at their pixels, "
                     "not spread; {} pixels unusable in every half written as they were",
                     out.report.negative_pixels, out.report.unusable_pixels));
  const auto write_start = std::chrono::steady_clock::now();
  write_image(args.output, out.image);
  out.report.times.insert(out.report.times.begin(), StageTime{"read and merge", read_seconds});
  out.report.times.push_back(
      {"write", std::chrono::duration<double>(std::chrono::steady_clock::now() - write_start).count()});
  if (args.verbose) print_report(args, input, out.report);
}

}  // namespace
}  // namespace darkroom::denoise

int main(int argc, char** argv) {
  darkroom::keep_freed_memory();
  using namespace darkroom;
  using namespace darkroom::denoise;
  Args args;
  CLI::App app{
      "Denoises a render from its partial renders (NFOR: Bitterli et al. 2016): the parts are "
      "checked and merged as exrmerge does, split into two halves of the samples, and the "
      "colour regressed on the albedo and normal AOVs (render --aov albedo,normal) with weights "
      "and errors measured from the halves. One merged file is denoised from its moment2 "
      "channels instead (independent sampler only: see docs/denoise.md)."};
  app.set_version_flag("--version", fmt::format("Darkroom denoise {}", kVersion));
  NforParams& p = args.params.nfor;
  app.add_option("parts", args.inputs,
                 "Partial renders of one render (two or more), or one merged render")
      ->required();
  app.add_option("-o,--output", args.output, "Denoised EXR to write (never one of the inputs)")
      ->required();
  app.add_option("--window", p.regression.window_radius,
                 "Radius of the regression window (2r+1 pixels square)")
      ->check(CLI::Range(1, 30))
      ->capture_default_str();
  app.add_option("--patch", p.regression.patch_radius,
                 "Radius of the NL-means patches that weigh neighbours")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  app.add_option("--bandwidths", args.bandwidths,
                 "Regression bandwidths k (comma-separated, at most 4); the least error wins per "
                 "pixel")
      ->capture_default_str();
  app.add_option("--features", args.features,
                 "Features to regress on: albedo, normal, albedo,normal or none (what the input "
                 "lacks is left out, with a warning)")
      ->capture_default_str();
  app.add_option("--variance", args.variance,
                 "Noise estimate of each half: halves (their difference), moments (each half's "
                 "moment2; refused for sobol parts, whose moments overstate their noise) or "
                 "scaled-moments (moments scaled to the halves' level)")
      ->capture_default_str();
  app.add_option("--ridge", p.regression.ridge,
                 "Ridge regularisation of the regression (relative to the window's weight; "
                 "features in unit range)")
      ->check(CLI::Range(1e-7, 1.0))
      ->capture_default_str();
  app.add_option("--raw-bound", p.raw_bound.sigmas,
                 "Hold every output value within this many standard errors of the raw merged "
                 "pixel (0: off)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_flag("--exact", p.exact,
               "The double-precision reference path (every weight from its definition): slow");
  app.add_option("--threads", args.threads,
                 "Worker threads (default: all cores); the output does not depend on it")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--force", args.input.merge.force,
               "As exrmerge: use parts whose scene hash, max depth, sampler, strategy or seed "
               "differ");
  app.add_flag("--allow-overlap", args.input.merge.allow_overlap,
               "As exrmerge: use parts whose sample ranges overlap");
  app.add_flag("--allow-gaps", args.input.merge.allow_gaps,
               "As exrmerge: use parts whose sample ranges leave holes");
  app.add_option("--on-bad-part", args.on_bad_part,
                 "As exrmerge: an unreadable or inconsistent part fails the run (fail) or is left "
                 "out with a warning (skip)")
      ->check(CLI::IsMember({"fail", "skip"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", args.quiet, "No progress bar");
  app.add_flag("-v,--verbose", args.verbose,
               "Print the halves, features, pixel counts, selection and each stage's time");
  // Hidden (empty group): the measurements of docs/denoise.md switch NFOR's fixes off.
  bool no_raw = false, no_second = false;
  app.add_flag("--no-raw-candidate", no_raw, "")->group("");
  app.add_flag("--no-second-pass", no_second, "")->group("");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "denoise: error: %s (see --help)\n", e.what());
    return 2;
  }
  p.raw_candidate = !no_raw;
  p.second_pass = !no_second;
  try {
    std::unique_ptr<tbb::global_control> limit;
    if (args.threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    args.threads);
    run(args);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "denoise: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "denoise: error: unknown failure\n");
  }
  return 1;
}
