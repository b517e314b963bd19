// exrcompare: is IMAGE.exr a render of the same picture as REF.exr? The z-test of
// renderer/merge/compare.h; prints the verdict, the passing fraction and the worst pixels.
// Exit status: 0 passed, 1 failed the test, 2 usage error or inputs that cannot be compared.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

#include "common/allocator.h"
#include "common/error.h"
#include "common/version.h"
#include "renderer/merge/compare.h"

namespace darkroom {
namespace {

int run(const std::string& image_path, const std::string& reference_path,
        const std::string& variance_path, const CompareParams& params, double spp) {
  const MergePart ours = load_part(image_path);
  const MergePart reference = load_part(reference_path);
  std::optional<MergePart> variance;
  if (!variance_path.empty()) variance = load_part(variance_path);
  if (!ours.header.plain && !reference.header.plain &&
      (ours.header.info.scene_hash != reference.header.info.scene_hash ||
       ours.header.info.max_depth != reference.header.info.max_depth))
    fmt::print(stderr,
               "exrcompare: note: scene hash or max depth differ ({} depth {}, {} depth {})\n",
               ours.header.info.scene_hash, ours.header.info.max_depth,
               reference.header.info.scene_hash, reference.header.info.max_depth);
  const CompareResult result =
      compare_to_reference(ours, reference, params, spp, variance ? &*variance : nullptr);
  const std::string reference_samples =
      variance ? "the reference's variance image" : fmt::format("{}", result.reference_samples);
  fmt::print(
      "{}: {} of {} pixel channels pass ({:.4f}%, needed {:.2f}%) at alpha {} Sidak-corrected to "
      "{:.3g}; {} vs {} samples; mean ratio {:.5f} +- {:.5f}\n",
      result.passed ? "PASS" : "FAIL", result.passing, result.channels,
      100 * result.passing_fraction(), 100 * params.pass_fraction, params.alpha,
      result.corrected_alpha, result.ours_samples, reference_samples, result.mean_ratio(),
      result.mean_ratio_error());
  if (result.non_finite > 0)
    fmt::print("{} pixel channels with a NaN, infinity or no samples (counted as failing)\n",
               result.non_finite);
  if (result.floored > 0)
    fmt::print("{} pixel channels with reference variance below {} (raised to it)\n",
               result.floored, params.variance_floor);
  const char* channel_names = params.xyz ? "XYZ" : "RGB";
  const Window& w = ours.image.data_window;
  for (const PixelComparison& pc : result.worst)
    fmt::print("  pixel ({}, {}) {}: {:.6g} vs reference {:.6g}, z {:.3g}, p {:.3g}\n", w.x + pc.x,
               w.y + pc.y, channel_names[pc.channel], pc.ours, pc.reference, pc.z, pc.p);
  return result.passed ? 0 : 1;
}

}  // namespace
}  // namespace darkroom

int main(int argc, char** argv) {
  darkroom::keep_freed_memory();
  using namespace darkroom;
  CLI::App app{
      "Tests whether IMAGE.exr and REF.exr are renders of the same picture, as Mitsuba 3's render "
      "tests do: per pixel channel z = |ours - ref| / sqrt(var/n + var/m) with var the reference's "
      "per-sample variance (from its moment2 channels or --reference-variance, at least the "
      "floor), n and m the sample counts; two-sided p-value, Sidak-corrected over the pixels; passes when enough pixel "
      "channels pass. Exit 0 pass, 1 fail, 2 usage error or incomparable inputs. The variances "
      "are those of independent samples: with --sampler sobol renders the test is conservative."};
  app.set_version_flag("--version", fmt::format("Darkroom exrcompare {}", kVersion));
  std::string image, reference, variance;
  CompareParams params;
  double spp = 0;
  bool mitsuba = false;
  app.add_option("image", image, "The render to test (a partial EXR of ours, or --spp for another)")
      ->required();
  app.add_option("reference", reference,
                 "The reference: a render of ours with moment2 channels, or any RGB EXR with "
                 "--reference-variance")
      ->required();
  app.add_option("--reference-variance", variance,
                 "The reference's per-sample variance as an RGB EXR (Mitsuba's *_var.exr), in "
                 "place of its moment2 channels; the reference's own noise is then left out");
  app.add_option("--alpha", params.alpha, "Significance level of the whole image")
      ->capture_default_str();
  app.add_option("--pass-fraction", params.pass_fraction,
                 "Fraction of pixel channels that must pass")
      ->capture_default_str();
  app.add_option("--variance-floor", params.variance_floor,
                 "Lower bound on the reference's per-sample variance (Mitsuba's 1e-4)")
      ->capture_default_str();
  app.add_option("--spp", spp, "Sample count of IMAGE when it has no darkroom:samples");
  app.add_option("--worst", params.worst_count, "How many of the worst pixel channels to print")
      ->capture_default_str();
  app.add_flag("--mitsuba", mitsuba,
               "Mitsuba 3's test exactly (test_renders.py): X, Y, Z channels (sRGB primaries; "
               "the variance converted as a colour, then floored) and z = |ours - ref| "
               "sqrt(n / var), leaving out the reference's own noise (right for a reference of "
               "many more samples)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "exrcompare: error: %s (see --help)\n", e.what());
    return 2;
  }
  if (mitsuba) {
    params.reference_noise = false;
    params.xyz = true;
  }
  try {
    return run(image, reference, variance, params, spp);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exrcompare: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "exrcompare: error: unknown failure\n");
  }
  return 2;
}
