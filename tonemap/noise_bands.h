// Noise amplification per luminance band. noise_gain.h's single figure is
// measured where its probe is well exposed; it cannot show an operator that lifts the dark end of
// an image — a wall 20 stops below the lamps, a render's unconverged shadows — to where the
// input's noise there becomes visible. Here the pixels are grouped by their clean input luminance
// in bands of `band_stops` stops below the image's largest luminance, and each band reports what
// a viewer sees: where the band lands on the display, and how much the noise moves its 8-bit
// sRGB codes.
//
// Inputs are a clean image and a noisy copy (a photograph with add_sensor_noise, or a converged
// render and a low-sample one), tone-mapped by the same operator. Per band:
//   level       mean sRGB code (0–255, unquantised) of the clean output's R, G, B
//   code_noise  rms over R, G, B of code(noisy output) − code(clean output), in 8-bit codes
//   input_noise rms of (L' − L)/L: the band's relative noise in the input (so bands compare)
//   gain        rms ln(Y'_out/Y_out) / rms ln(L'/L) where both are positive: noise_gain.h's figure
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/image.h"

namespace darkroom {

struct BandNoise {
  double top_stops = 0;  // band: clean Lw in (Lmax·2^-(top + band_stops), Lmax·2^-top]
  std::size_t pixels = 0;
  double level = 0, code_noise = 0, input_noise = 0, gain = 0;
};

// `bands` bands of `band_stops` each, from the largest finite clean luminance (Reinhard weights)
// down; empty bands have pixels = 0. The four images must have one size; outputs display-linear
// (what the operators return), encoded here with sRGB.
std::vector<BandNoise> noise_by_band(const Image& clean_in, const Image& noisy_in,
                                     const Image& clean_out, const Image& noisy_out,
                                     double band_stops = 2.0, int bands = 12);

// A camera sensor's noise on `clean` (RGB(A), >= 0): per channel independently (so there is
// chroma noise), L' = max(0, L + σ(L)·n), n ~ N(0, 1), σ² = shot² · Lmax · L + (Lmax · 2^-floor_stops)²:
// shot noise that is `shot` relative at the largest luminance Lmax, and a read-noise floor
// `floor_stops` below it, clipped at black as a camera's raw values are. Deterministic in `seed`.
Image add_sensor_noise(const Image& clean, double floor_stops = 16.0, double shot = 0.01,
                       std::uint32_t seed = 1);

// What a viewer sees where a picture's input is darkest, with no clean reference (a photograph
// and any tool's picture of it): over the darkest `fraction` of the input's pixels (Reinhard
// luminance; ties by index; the image's border pixels left out after the ranking), the mean
// 8-bit code of R, G, B and the rms high-pass of the codes, each code minus the mean of its 3×3
// neighbourhood. `encoded`: display-encoded values in [0, 1] (what read_image gives for an 8-bit
// file), quantised to 8-bit codes here; same size as `input`.
// With `snr` (one per pixel, local_snr or render_snr below): also the fraction of those pixels
// whose signal is at least ten times its noise.
struct DarkBandNoise {
  std::size_t pixels = 0;
  double level = 0, noise = 0, snr10_fraction = 0;
};
DarkBandNoise dark_band_noise(const Image& input, const Image& encoded, double fraction = 0.1,
                              const std::vector<float>* snr = nullptr);

// Per-pixel signal-to-noise ratio of an input, the smallest of R's, G's and B's, for "nothing
// changes where the signal is ten times its noise" (largest_code_change below).
// render_snr: from a converged render of the same scene read with all its channels (R, G, B,
// moment2.R/G/B, as render writes them): signal = its mean, noise = sqrt(per-sample variance /
// spp), the noise of an `spp`-sample render with independent samples.
std::vector<float> render_snr(const Image& reference, int spp);
// local_snr, without a reference (a photograph): signal = the 5×5 mean of the channel, noise =
// the rms over the same 5×5 of each pixel's high-pass (value minus its 3×3 mean) times √(9/8)
// (white noise keeps 8/9 of its variance in that high-pass). Texture and edges count as noise
// too, so the ratio understates the SNR where the image is textured: a lower bound.
// With `level_snr`: also each pixel's SNR by the image's own noise at its level (the smallest of
// R's, G's and B's): the pixels binned by their 5×5 mean in half stops, a level's noise the
// median of the bin's relative noise (texture and edges raise a pixel's rms, never lower it, so
// a level whose pixels are mostly clean has a high SNR); +Inf at a level with fewer than 64
// pixels. A textured pixel at such a level has a high level SNR, though its local SNR is low.
std::vector<float> local_snr(const Image& input, std::vector<float>* level_snr = nullptr);
// The largest difference of an 8-bit code of R, G or B between two encoded pictures (values in
// [0, 1], quantised here) over the pixels whose snr >= threshold, how many pixels those are, and
// how many of them change by more than 2 codes.
struct CodeChange {
  std::size_t pixels = 0, over_two = 0;
  int largest = 0;
};
CodeChange largest_code_change(const Image& a, const Image& b, const std::vector<float>& snr,
                               double threshold = 10);

// A clean probe for noise_by_band: a grey-and-colour ramp falling over `stops` stops from 1 at
// the left, with a gentle vertical variation (no black pixel).
Image noise_band_probe(int width = 768, int height = 64, double stops = 24.0);

}  // namespace darkroom
