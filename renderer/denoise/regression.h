// NFOR's collaborative first-order regression (Bitterli et al. 2016, sect. 5.2): around every
// pixel p, a weighted least-squares fit of the colour as an affine function of the features over
// the window |q - p| <= R,
//   x_q = [1, (q - p) / R, f(q) - f(p)],   beta_p = argmin sum_q w_pq |y_q - beta^T x_q|^2
//                                                   + ridge * (sum_q w_pq) * |beta without its intercept|^2,
// the weights w_pq being NL-means weights of the *guide* (the other half's colour), its three
// channels' patch distances averaged (nl_means.h; NFOR sect. 5.2 weights by colour alone: the
// features enter the fit, not the weights). Every fit predicts the whole window, and each pixel
// q takes the weighted mean of all predictions that cover it (collaborative filtering):
//   out(q) = sum_p w_pq beta_p^T x_q(p) / sum_p w_pq.
// The ridge term is not in NFOR: without it a window whose features barely vary fits their noise
// (the reference implementation's overfitting); with features scaled to unit range by the caller,
// a feature that varies by much less than sqrt(ridge) over the window is effectively ignored,
// and the fit falls back towards the weighted mean (NL-means). It also keeps every system
// positive definite, so a Cholesky factorisation in float solves it.
//
// Pixels marked unusable (0 in `usable`) fit nothing and are nobody's neighbour; their output
// is their own colour. A data weight d (optional, in [0, 1]) scales how much pixel q counts in
// every fit (w_pq d_q) and how much the fit centred at p counts in the gathers (w_pq d_p); q's
// own output is still the gather of the fits covering it. One result per bandwidth, from the
// same fits' distances.
#pragma once

#include <vector>

#include "renderer/denoise/buffer.h"

namespace darkroom::denoise {

inline constexpr int kMaxFeatures = 6;    // albedo.R/G/B, normal.X/Y/Z
inline constexpr int kMaxBandwidths = 4;  // of the fast path

struct RegressionParams {
  int window_radius = 9;                 // R: 19 x 19 windows (NFOR's)
  int patch_radius = 3;                  // 7 x 7 patches for the weights
  std::vector<float> bandwidths{0.5f, 1.0f};  // NFOR's two (sect. 5.3)
  float ridge = 1e-3f;                   // > 0
};

struct RegressionInput {
  const Buffer& colour;    // 3 channels: what is fitted
  const Buffer& guide;     // 3 channels: whose patches give the weights
  const Buffer& variance;  // 3 channels: the guide's variance
  const Buffer& features;  // 0..kMaxFeatures channels, scaled by the caller
  const Buffer* usable = nullptr;  // 1 channel of 0/1, or null: all usable
  const Buffer* data_weight = nullptr;  // 1 channel in [0, 1], or null: all 1
};

// Float, tiled and vectorised; deterministic for any thread count.
std::vector<Buffer> collaborative_regression(const RegressionInput& in,
                                             const RegressionParams& params);

// The reference: per pixel, the weights from their definition, the system built and solved in
// double (Eigen), the predictions gathered pixel by pixel. Slow; for tests and --exact.
std::vector<Buffer> collaborative_regression_exact(const RegressionInput& in,
                                                   const RegressionParams& params);

}  // namespace darkroom::denoise
