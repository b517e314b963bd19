// denoise: partial renders (or one merged file) -> a denoised float image, by NFOR (nfor.h).
// This is the glue between the files and the algorithm: which channels are the colour, the
// features and the moments; which pixels can be used; how noisy each half is (variance.h); what
// the output's header says.
//
// Pixels:
// - A half's pixel without samples (every part of the half held NaN or infinity there and the
//   merge left it out: exrmerge's policy), or with a negative or non-finite colour, is unusable
//   in that half; it takes the other half's value, as an outlier does (outliers.h), so nothing
//   of it is spread. Unusable in both halves: the output is the raw merged pixel.
// - Outliers (fireflies) of either half: outliers.h.
// Features: albedo.R/G/B and normal.X/Y/Z as render --aov writes them; whatever of the requested
// set the input lacks is left out (and reported). Albedo differences are used as they are (unit
// range), normal differences halved (their range is 2).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/image.h"
#include "renderer/denoise/denoise_input.h"
#include "renderer/denoise/nfor.h"
#include "renderer/denoise/variance.h"

namespace darkroom::denoise {

inline constexpr const char* kDenoiserAttribute = "darkroom:denoiser";
inline constexpr const char* kDenoiseParamsAttribute = "darkroom:denoiseParams";

// Below this albedo (emitters and the background have 0) the colour is divided by this.
inline constexpr float kAlbedoFloor = 0.02f;

struct DenoiseParams {
  NforParams nfor;
  // The halves by default, for every sampler (docs/denoise.md#the-noise-estimate); the moments
  // are refused for sobol parts, whose moment2 overstates their noise.
  VarianceEstimate variance = VarianceEstimate::Halves;
  std::vector<std::string> features{"albedo", "normal"};  // wanted, in this order
  // Filter the colour divided by the albedo (the lighting, smooth across textures), multiply
  // back after: albedo demodulation, as production denoisers do (Bako et al. 2017, "Kernel-
  // predicting convolutional networks for denoising Monte Carlo renderings"; Schied et al. 2017,
  // "Spatiotemporal variance-guided filtering"). Not in NFOR, whose colour weights find few
  // matching patches on a high-contrast texture.
  bool demodulate = true;
};

struct DenoiseReport {
  bool halves = false;                      // two halves (else one merged image)
  bool demodulated = false;                 // the colour was divided by the albedo
  std::vector<std::string> features_used;   // of the wanted ones
  std::vector<std::string> features_missing;
  std::int64_t nonfinite_pixels = 0;  // part pixels the merge left out for NaN/infinity
  std::int64_t negative_pixels = 0;   // half pixels with a negative or non-finite colour
  std::int64_t empty_pixels = 0;      // half pixels without samples
  std::int64_t outliers = 0;          // half pixels kept out of the filters as fireflies
  std::int64_t unusable_pixels = 0;   // unusable in every half: written as the raw input
  std::int64_t clamped_values = 0;    // output values below 0 (a fit's undershoot) set to 0
  std::int64_t bounded_values = 0;    // output values held near the raw pixel (nfor.h RawBound)
  std::vector<StageTime> times;
  std::vector<double> chosen;  // nfor.h
};

struct DenoiseOutput {
  Image image;  // R, G, B; the merged input's header plus kDenoiserAttribute, kDenoiseParamsAttribute
  DenoiseReport report;
};

// UserError when the input cannot be denoised honestly (variance.h, docs/denoise.md).
DenoiseOutput denoise(const DenoiseInput& input, const DenoiseParams& params,
                      const ProgressFn& progress = {});

// "window 9, patch 3, bandwidths 0.5,1, ...": what kDenoiseParamsAttribute records.
std::string describe_params(const DenoiseParams& params, const DenoiseReport& report);

}  // namespace darkroom::denoise
