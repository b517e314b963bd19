// exrmerge: the exact, sample-weighted merge of partial renders (see renderer/merge/merge.h).
// Parses options, loads each part, hands it to the merge, writes the result; every failure is one
// line on stderr and a non-zero exit.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "common/allocator.h"
#include "common/error.h"
#include "common/version.h"
#include "common/image_io.h"
#include "renderer/merge/merge.h"

namespace darkroom {
namespace {

struct Args {
  std::vector<std::string> inputs;
  std::string output;
  MergeOptions merge;
  BadPartPolicy on_bad_part = BadPartPolicy::Fail;
  bool verbose = false;
};

void warn(const std::string& line) { fmt::print(stderr, "exrmerge: warning: {}\n", line); }

std::string describe_part(const PartSummary& part) {
  const PartHeader& h = part.header;
  if (h.plain) return fmt::format("{}: plain EXR, 1 sample", h.name);
  return fmt::format(
      "{}: {} samples ({}), seed {}, scene {}, max depth {}, {:.1f} s, {} non-finite pixels",
      h.name, h.info.samples, h.info.ranges.empty() ? "no ranges" : format_ranges(h.info.ranges),
      h.info.seed, h.info.scene_hash.empty() ? "(none)" : h.info.scene_hash, h.info.max_depth,
      h.info.render_seconds, part.nonfinite_pixels);
}

void run(const Args& args) {
  if (!has_exr_extension(args.output))
    fail("-o {}: the merged image must be an .exr (float32 keeps the samples exact)", args.output);
  check_input_files(args.inputs, args.output);

  MergeAccumulator accumulator(args.merge);
  const std::size_t skipped = add_part_files(accumulator, args.inputs, args.on_bad_part, warn);

  MergeResult result = accumulator.finish();
  const MergeReport& report = result.report;
  for (const std::string& line : report.warnings) warn(line);
  if (skipped > 0)
    warn(fmt::format("merged {} of {} parts; {} skipped", accumulator.part_count(),
                     args.inputs.size(), skipped));
  write_image(args.output, result.image);

  if (args.verbose) {
    for (const PartSummary& part : report.parts) fmt::print("{}\n", describe_part(part));
    fmt::print("merged {} samples ({}) from {} parts into {}\n", report.total_samples,
               report.ranges.empty() ? "no ranges" : format_ranges(report.ranges),
               report.parts.size(), args.output);
    if (report.has_stderr)
      fmt::print("mean standard error: R {:.6g} G {:.6g} B {:.6g}{}\n", report.mean_stderr[0],
                 report.mean_stderr[1], report.mean_stderr[2],
                 report.pixels_without_stderr
                     ? fmt::format(" ({} pixels with under 2 samples left out)",
                                   report.pixels_without_stderr)
                     : "");
    else
      fmt::print("no standard error: it needs moment2.R/G/B channels and at least 2 samples\n");
  }
}

}  // namespace
}  // namespace darkroom

int main(int argc, char** argv) {
  darkroom::keep_freed_memory();
  using namespace darkroom;
  Args args;
  CLI::App app{
      "Merges partial-sample EXR renders into one, weighted by each part's sample count.\n"
      "stderr.R/G/B = sqrt(per-sample variance / (n - 1)): the standard error of the mean for "
      "darkroom:sampler independent, an overestimate of it (an upper bound in practice, by a "
      "factor growing with n) for sobol, whose stratified samples converge faster."};
  app.set_version_flag("--version", fmt::format("Darkroom exrmerge {}", kVersion));
  app.add_option("parts", args.inputs, "Partial renders (or plain EXRs, one sample each) to merge")
      ->required();
  app.add_option("-o,--output", args.output, "Merged EXR to write (never one of the inputs)")
      ->required();
  app.add_flag(
      "--force", args.merge.force,
      "Merge parts whose scene hash, max depth, sampler, strategy or seed differ (the output's "
      "hash is then 'mixed:...', its sampler or strategy 'mixed' when those differ)");
  app.add_flag("--allow-overlap", args.merge.allow_overlap,
               "Merge parts whose sample ranges overlap (repeated samples fake convergence)");
  app.add_flag("--allow-gaps", args.merge.allow_gaps,
               "Merge parts whose sample ranges leave holes (by default a gap is an error naming "
               "the missing samples: a task that died)");
  std::string on_bad_part = "fail";
  app.add_option(
         "--on-bad-part", on_bad_part,
         "What an unreadable or inconsistent part does: fail (the merge fails) or skip (it is "
         "left out, with a warning)")
      ->check(CLI::IsMember({"fail", "skip"}))
      ->capture_default_str();
  app.add_flag("-v,--verbose", args.verbose,
               "Print each part, the merged ranges and the mean standard error");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "exrmerge: error: %s (see --help)\n", e.what());
    return 2;
  }
  args.on_bad_part = on_bad_part == "skip" ? BadPartPolicy::Skip : BadPartPolicy::Fail;
  try {
    run(args);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exrmerge: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "exrmerge: error: unknown failure\n");
  }
  return 1;
}
