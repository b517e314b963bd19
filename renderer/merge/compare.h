// Statistical comparison of a render with a reference render, as Mitsuba 3's render tests do it
// (src/render/tests/test_renders.py, z_test): per pixel channel a two-sided z-test of "our mean
// equals the reference's", Sidak-corrected over the pixels, and the image passes when at least
// 99.75% of its pixel channels pass.
//
// Per pixel channel, with n our sample count, m the reference's, and the reference's per-sample
// variance var_ref = max(var, variance_floor), var being m/(m-1) (moment2 - mean^2) from the
// reference's moment2 channels or, when given, the reference's variance image (Mitsuba's
// *_var.exr, taken as it is):
//   z = |ours - ref| / sqrt(var_ref / n + var_ref / m),   p = 2 (1 - Phi(z)) = erfc(z / sqrt 2),
// passing when p > alpha' = 1 - (1 - alpha)^(1 / pixels) (Sidak). Mitsuba's statistic is
// |ours - ref| sqrt(n / var_ref): ours adds the reference's own noise (var_ref / m), which is
// negligible for a converged reference and keeps two equal-sized independent renders from
// failing on the reference's noise alone; `reference_noise = false` gives Mitsuba's exactly
// (and is forced with a variance image, whose sample count is unknown).
// Mitsuba's floor of 1e-4 on the variance (its "sanitize") is ours too: a pixel of (nearly) zero
// variance then passes only when the means agree to about 1e-2 / sqrt(n).
// Mitsuba tests X, Y, Z rather than R, G, B (`xyz`): the render and the reference converted with
// the sRGB primaries' matrix (Mitsuba's srgb_to_xyz), the variance image with the same matrix
// as if it were a colour, as Mitsuba converts it (not propagated through the channels'
// covariances, which it does not record), then floored.
// Non-finite values in either image fail their pixel channel and are counted apart.
//
// Both variances stand for the variance of independent samples. Under the Sobol sampler
// (renderer/sampler.h) a mean's real error is smaller than var / n says, so the test is
// conservative there: it still holds its false-alarm rate, with less power to see a bias.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "common/image.h"
#include "renderer/merge/merge.h"

namespace darkroom {

struct CompareParams {
  double alpha = 0.01;            // significance level of the whole image, before Sidak
  double pass_fraction = 0.9975;  // of the pixel channels that must pass
  double variance_floor = 1e-4;   // lower bound on the reference's per-sample variance
  bool reference_noise = true;    // add var_ref / m to the variance of the difference
  bool xyz = false;               // test X, Y, Z (sRGB primaries) instead of R, G, B
  int worst_count = 5;            // how many of the worst pixel channels to report
};

// Mitsuba's exactly: X, Y, Z and without the reference's own noise.
inline CompareParams mitsuba_compare_params() {
  CompareParams p;
  p.reference_noise = false;
  p.xyz = true;
  return p;
}

struct PixelComparison {
  int x = 0, y = 0, channel = 0;  // in the data window; channel 0..2 = R, G, B (or X, Y, Z)
  double ours = 0, reference = 0, z = 0, p = 0;
};

struct CompareResult {
  bool passed = false;
  std::int64_t channels = 0;    // pixel channels tested: 3 per pixel
  std::int64_t passing = 0;     // of them, with p > corrected alpha
  std::int64_t non_finite = 0;  // failing because a value was NaN or infinite
  std::int64_t floored = 0;     // whose reference variance was raised to the floor
  double corrected_alpha = 0;   // Sidak's per-test level
  double ours_samples = 0, reference_samples = 0;  // reference_samples 0: unknown (variance image)
  // Sums of the finite pixel channels tested (both finite), for the ratio of the image means, and
  // the variance of ours_sum - reference_sum from the (floored) variances, for its error.
  double ours_sum = 0, reference_sum = 0, difference_variance = 0;
  std::vector<PixelComparison> worst;  // by decreasing z (non-finite first)
  double passing_fraction() const { return channels ? double(passing) / double(channels) : 0; }
  double mean_ratio() const { return reference_sum != 0 ? ours_sum / reference_sum : 0; }
  // The standard error of mean_ratio() (independent pixels; the reference's sum taken as exact).
  double mean_ratio_error() const {
    return reference_sum != 0 ? std::sqrt(difference_variance) / std::fabs(reference_sum) : 0;
  }
};

// `ours` and `reference` as loaded by load_part(). Without `reference_variance`, the reference
// needs moment2.R/G/B and at least two samples; with it (an image of the per-sample variance
// in R, G, B, such as Mitsuba's *_var.exr) the reference may be a plain EXR. Ours needs R, G, B
// and its sample count (darkroom:samples, or ours_samples > 0 for a plain EXR such as another
// renderer's). Windows must agree. UserError otherwise, naming the file.
CompareResult compare_to_reference(const MergePart& ours, const MergePart& reference,
                                   const CompareParams& params, double ours_samples = 0,
                                   const MergePart* reference_variance = nullptr);

}  // namespace darkroom
