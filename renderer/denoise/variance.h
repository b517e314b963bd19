// How noisy each half's mean is, per pixel and colour channel: the variance every stage of NFOR
// weighs differences by. Three estimates, one chosen by measurement (docs/denoise.md):
#pragma once

#include <array>
#include <optional>
#include <string>

#include "renderer/denoise/buffer.h"

namespace darkroom::denoise {

enum class VarianceEstimate {
  // From the two halves' difference (dual buffers): E[(A - B)^2] = var A + var B for independent
  // halves, split between them by sample count. One degree of freedom per pixel.
  Halves,
  // From each half's own samples: (moment2 - mean^2) / (n - 1). The per-sample spread, which
  // overstates the error of a stratified (Sobol) mean.
  Moments,
  // Moments rescaled by the local ratio of the halves' squared difference to the moments'
  // prediction of it, both summed over a (2r + 1)^2 box (Rousselle, Knaus and Zwicker 2012):
  // the moments' shape, the halves' level.
  ScaledMoments,
};

const char* variance_estimate_name(VarianceEstimate estimate);  // halves, moments, scaled-moments
std::optional<VarianceEstimate> parse_variance_estimate(const std::string& name);

// What an estimate needs of one half: its mean, its mean of squares and its samples per pixel.
struct HalfMoments {
  const Buffer& mean;     // 3 channels
  const Buffer& moment2;  // 3 channels (may be empty for Halves)
  const Buffer& count;    // 1 channel: samples behind each pixel (0: none)
};

// The variance of each half's mean ([0]: a, [1]: b). Pixels without samples in a half get 0.
std::array<Buffer, 2> half_variances(const HalfMoments& a, const HalfMoments& b,
                                     VarianceEstimate estimate, int box_radius = 10);

// The variance of one mean from its moments (the single-file input).
Buffer moment_variance(const HalfMoments& m);

// Sums over the (2r + 1)^2 box around each pixel, cut at the image's edges (summed area table,
// in double).
Buffer box_sum(const Buffer& in, int radius);

}  // namespace darkroom::denoise
