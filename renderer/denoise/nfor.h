// NFOR: Bitterli, Rousselle, Moon, Iglesias-Guitian, Adler, Mitchell, Jarosz and Novak 2016,
// "Nonlinearly Weighted First-order Regression for Denoising Monte Carlo Renderings" (Computer
// Graphics Forum 35(4)), on two halves A and B of the samples:
//   5.1  features prefiltered: NL-means of each half's features, weighted by the other half's;
//   5.2  colour of each half regressed on the other half's prefiltered features (regression.h),
//        weighted by the other half's colour, at every bandwidth;
//   5.3  the error of each candidate estimated from the halves (A's result against B, which it
//        never saw), the error maps smoothed by NL-means, the candidate of least error chosen
//        per pixel and channel, the choice smoothed and blended;
//   5.4  a second pass: the blended result regressed once more on the merged features, weighted
//        by itself.
// Candidates of 5.3: every bandwidth, and — not in NFOR — the raw merged image, whose error is
// its variance: where no regression beats the noise (glass, mirrors, fine detail the features
// miss) the raw pixels win rather than the least bad blur. Also not in NFOR: each pixel's error
// estimates are pooled by the error filter in units of that pixel's own error scale
// (ErrorScale), and 5.4 leaves the pixels 5.3 kept raw as they are and learns nothing from them.
// Halves of unequal size: a half's share s of the samples weighs it (the output is
// s_A F_A + s_B F_B, as the raw merge is), and every error formula below carries the shares.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "renderer/denoise/buffer.h"
#include "renderer/denoise/nl_means.h"
#include "renderer/denoise/regression.h"

namespace darkroom::denoise {

// The safeguard (not in NFOR): every output value is held within `sigmas` standard errors of
// the raw merged pixel (nfor.cpp). Further off, its error exceeds the raw pixel's by far
// whatever the truth. That happened where a regression window holds one very bright sample
// that is no outlier by the test of outliers.h (a glossy highlight at a few samples, where its
// neighbours are noisy too), before ErrorScale and 5.4's raw pixels; it stays as the last
// guard. Measured on three scenes at 4-64 spp (docs/denoise.md#the-method): 3 standard errors.
struct RawBound {
  float sigmas = 3.0f;  // 0: no bound
  int radius = 2;       // of the box whose median variance is the pixel's standard error
};

// The scale each pixel's error estimates are divided by before 5.3's error filter pools them
// (not in NFOR): the larger of the median of the raw variance over the (2 radius + 1)^2 box
// around it, over the median's share of the mean (one degree of freedom per pixel), and
// `floor` times relMSE's own weight x^2 + 0.01 (x: the raw pixel). Pooled as they are, the
// errors of a pixel 10^5 times noisier than its neighbours (a glossy highlight of a small light
// found by one sample in four) decide its neighbours' choice: its raw variance, spread by the
// filter, makes the raw candidate lose wherever it lands, and a blur wins there. In units of
// each pixel's noise, every pixel weighs alike; the floor keeps noiseless pixels (an emitter)
// from deciding in turn. Measured on eight scenes at 4-64 spp (docs/denoise.md#the-method).
struct ErrorScale {
  int radius = 2;
  float floor = 0.1f;
};

struct NforParams {
  // 5.2: 7 x 7 patches (NFOR's); 17 x 17 windows, not NFOR's 19 x 19: measured better on three
  // scenes at 16 and 64 spp, for 0.8 of the regression's work; bandwidths k 1, 2, not NFOR's
  // 0.5, 1: with ErrorScale, measured better on eight scenes at 4-64 spp but four cells within
  // 5% behind, for the same work (docs/denoise.md).
  RegressionParams regression{8, 3, {1.0f, 2.0f}};
  // NFOR's radii and bandwidths; weights shared by each feature's three channels and by the
  // three channels of an error map (NFOR weighs each channel alone: three times the work).
  NlMeansParams feature_filter{5, 3, 0.5f, 3};        // 5.1
  NlMeansParams error_filter{9, 1, 1.0f, 3};          // 5.3: error and selection maps
  NlMeansParams final_feature_filter{2, 3, 0.5f, 3};  // 5.4
  float final_bandwidth = 1.0f;                     // 5.4
  bool raw_candidate = true;                        // the raw image competes in 5.3
  bool scaled_errors = true;                        // errors pooled in units of ErrorScale
  ErrorScale error_scale;
  bool second_pass = true;                          // 5.4
  RawBound raw_bound;                               // the output near the raw pixel
  bool exact = false;                               // the double-precision references throughout
};

struct HalfData {
  Buffer colour;    // 3 channels: the half's mean
  Buffer variance;  // 3 channels: of that mean
  Buffer features;  // scaled to unit range (same channels in both halves)
  double share = 0.5;  // of all samples
};

struct StageTime {
  std::string stage;
  double seconds = 0;
};

struct NforResult {
  Buffer colour;
  std::vector<StageTime> times;
  // Per candidate (raw first when it competes, then the bandwidths): the mean selection weight.
  std::vector<double> chosen;
  std::size_t bounded = 0;  // output values held near the raw pixel (nfor.cpp)
};

// Fraction done in [0, 1], called from the calling thread between the stages' tiles.
using ProgressFn = std::function<void(double)>;

// `usable`: 1 channel of 0/1 (0: pixel unusable in both halves: nobody's neighbour, output is
// its input). Halves' pixels unusable in one half only are the caller's to fill in beforehand.
NforResult nfor_halves(const HalfData& a, const HalfData& b, const Buffer& usable,
                       const NforParams& params, const ProgressFn& progress = {});

// One image, no halves (a merged file): 5.4 alone, weighted by the image itself and its
// variance, on the unfiltered features.
NforResult nfor_single(const Buffer& colour, const Buffer& variance, const Buffer& features,
                       const Buffer& usable, const NforParams& params,
                       const ProgressFn& progress = {});

}  // namespace darkroom::denoise
