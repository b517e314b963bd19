// Non-local means with the variance-aware patch distance of Rousselle, Knaus and Zwicker 2012
// ("Adaptive rendering with non-local means filtering", ACM TOG 31(6)), the filter NFOR uses for
// its features, its error maps and its regression weights (Bitterli et al. 2016, "Nonlinearly
// Weighted First-order Regression for Denoising Monte Carlo Renderings", sect. 5.1-5.3).
//
// Between pixel p and q = p + delta, per channel c of a guide u with variance v:
//   term(i) = [(u(i) - u(i+delta))^2 - (v(i) + min(v(i), v(i+delta)))] / (v(i) + v(i+delta) + eps)
//   D_c(p, q) = the mean of term over the patch offsets n (|n| <= patch radius) for which both
//               p + n and q + n lie in the image
//   weight = exp(-max(0, D) / k^2)
// Subtracting the variances removes the expected squared difference of two noisy values of the
// same mean (the min() is Rousselle's cancellation of the part p and q share); dividing by the
// summed variances measures the difference in standard errors; k, the bandwidth, scales it. The
// bandwidth multiplies the variance sum and eps together (Rousselle adds eps outside k^2), so one
// distance serves every bandwidth: D(k) = D(1) / k^2. Each term is clamped at kDistanceClamp so
// that a zero-variance neighbour (a black background, eps alone below) cannot overflow a patch.
//
// Channels are weighed one by one or in groups (NlMeansParams::channel_group); the regression's
// weights combine the three colour channels (regression.h). Pixels marked unusable (a 0 in
// `usable`) give no weight to anything.
#pragma once

#include <algorithm>
#include <vector>

#include "renderer/denoise/buffer.h"

namespace darkroom::denoise {

struct NlMeansParams {
  int window_radius = 5;   // the neighbours q: |q - p| <= window_radius in x and y
  int patch_radius = 3;    // patches of (2 * patch_radius + 1)^2 pixels
  float bandwidth = 0.5f;  // k
  // Channels that share one weight, their distances averaged: 1 filters every channel with its
  // own weight (NFOR's scalar features); 3 weighs an RGB triple (or a normal) as one, for a third
  // of the work.
  int channel_group = 1;
};

inline constexpr float kVarianceFloor = 1e-10f;   // eps, in units of the squared values
inline constexpr float kDistanceClamp = 1e4f;     // per term

// One term of the patch distance, in float (the fast paths) and in double (the references).
template <typename T>
inline T patch_term(T up, T uq, T vp, T vq) {
  const T diff = up - uq;
  const T term = (diff * diff - (vp + std::min(vp, vq))) / (vp + vq + T(kVarianceFloor));
  return std::min(term, T(kDistanceClamp));
}

// Filters every channel c of each image by the weights of guide channel c's group (images,
// guide and variance have the same size and channel count, a multiple of the group). `usable` (one channel, 0 or 1, or null for
// all usable): unusable pixels are nobody's neighbour and keep their own value. Float, tiled,
// vectorised; deterministic for any thread count.
std::vector<Buffer> nl_means(const std::vector<const Buffer*>& images, const Buffer& guide,
                             const Buffer& variance, const NlMeansParams& params,
                             const Buffer* usable = nullptr);

// The same, pixel by pixel in double with every patch summed directly: the reference the tests
// hold nl_means against.
std::vector<Buffer> nl_means_exact(const std::vector<const Buffer*>& images, const Buffer& guide,
                                   const Buffer& variance, const NlMeansParams& params,
                                   const Buffer* usable = nullptr);

}  // namespace darkroom::denoise
