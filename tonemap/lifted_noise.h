// Ours, against the noise that Durand's base compression lifts into view (durand.h,
// --noise-snr): an edge-preserving smoothing of the tone-mapped picture, confined to pixels
// whose input signal is under a given multiple of its noise and whose base lies in the lower
// half of the image's (where the compression lifts it). A pixel whose signal is at or above
// that multiple is never changed, so what is well exposed stays as the operator maps it.
//
// Per pixel the weight is the product of
//  - the input's local SNR (local_snr of noise_bands.h: the 5×5 mean over the 5×5 rms of the
//    3×3 high-pass; texture counts as noise, a lower bound): 1 at or below 0.8·snr, 0 at or
//    above snr, log-linear between;
//  - the same ratio with a robust noise (1.4826 · the median |high-pass| over the 5×5, so that
//    one edge or a few fireflies in the window are not taken for noise), taken per channel on
//    the picture itself, whose relative noise is the input's (Durand keeps the detail's slope);
//  - the base band: 1 a stop or more below the median of log luminance, 0 at and above it.
// Filter, per channel R, G, B, on display values v = linear^(1/2.4) (close to what sRGB and a
// 2.2 gamma show, so that the level a viewer sees is kept): the 5×5 mean weighted by
// max(0, 1 − (Δv / (3 σ))²), σ the robust noise above: neighbours further than three noise
// deviations away — an edge, texture stronger than the noise — take no part. The result is
// blended with the pixel by the weight.
#pragma once

#include <span>
#include <vector>

#include "common/image.h"

namespace darkroom {

struct LiftedNoiseParams {
  double snr = 10;             // pixels at or above this SNR are left as they are
  double ramp = 0.8;           // full smoothing at or below ramp·snr
  double range_sigmas = 3;     // the filter's range: this many robust noise deviations
  double display_power = 2.4;  // v = linear^(1/display_power)
};

// The SNR weight in [0, 1] of a pixel of local SNR `snr_value` (above).
float lifted_noise_weight(float snr_value, const LiftedNoiseParams& params);

// Smooths `picture` (display-linear RGB(A), the operator's output) where `weight` (one per
// pixel, in [0, 1]: the SNR weight times the base band's) is > 0, in place. Returns the number
// of pixels changed.
std::size_t smooth_lifted_noise(Image& picture, std::span<const float> weight,
                                const LiftedNoiseParams& params = {});

}  // namespace darkroom
