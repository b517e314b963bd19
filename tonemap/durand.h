// Durand & Dorsey 2002, "Fast Bilateral Filtering for the Display of High-Dynamic-Range Images"
// (SIGGRAPH), sect. 6 and the authors' published pseudocode: the log-luminance is split by a
// bilateral filter into a base layer, whose contrast is compressed, and a detail layer, kept.
#pragma once

#include "common/image.h"
#include "tonemap/bilateral.h"
#include "tonemap/luminance.h"
#include "tonemap/operator.h"

namespace darkroom {

struct DurandParams {
  LuminanceWeights weights =
      kReinhardWeights;                  // intensity I; the report's; kDragoWeights = Durand's code
  double sigma_spatial_fraction = 0.02;  // σs as a fraction of the image's larger side (sect. 6)
  double sigma_spatial = 0;              // σs in pixels; > 0 overrides the fraction (crops, tests)
  double sigma_range = 0.4;              // σr in log10 units (sect. 6)
  // Ours, measured (docs/tonemap.md, "Dark noise"): the base compressed to 20:1 over its 1st to
  // 98th percentiles, the 98th mapped to 1 (the brightest 2% of the base may clip, as a sun disk
  // should), and lifted noise smoothed. The paper's mapping (paper() below): 5:1 over the base's
  // min to max, which lifts a background 20 stops below the lamps to within 5:1 of them, with its
  // noise, and flattens the picture on an sRGB display (the paper's 5:1 was shown with no display
  // gamma).
  double contrast = 20;  // target base contrast (the pseudocode's targetContrast; the paper's: 5)
  // Robust base range: γ and the anchor use these percentiles of log F instead of min and max
  // (a few hot pixels or a sun otherwise set the whole compression). Off: the paper's min and max.
  bool robust_range = true;
  double robust_low_percentile = 1;
  double robust_high_percentile = 98;
  // Dark-noise remedy, ours (durand.cpp): the base range compressed to `contrast` reaches at most
  // base_floor_stops below the floor_percentile of the luminance; a base below that floor keeps
  // the scene's own contrast instead of being lifted towards 1/contrast with its noise.
  // 0: the paper's rule (min to max of the base).
  double base_floor_stops = 12;
  double floor_percentile = 99;
  // Against lifted noise, ours (lifted_noise.h): where the input's local signal is under
  // noise_snr times its noise and the base lies below its median, the picture is smoothed by an
  // edge-preserving 5×5 filter in display values; a pixel at noise_snr or above is not changed.
  // 0: off.
  double noise_snr = 10;
  // The SNR the smoothing reads is the larger of the local one and the one of the pixel's level
  // by the image's own noise there (noise_bands.h, local_snr): texture over a clean level is
  // kept. false: the local SNR alone (texture counts as noise).
  bool noise_by_level = true;
  bool exact = false;         // brute-force bilateral filter (slow reference) instead of the grid
  double exact_window = 3.0;  // exact path: window half-side in σs
  BilateralGridSettings grid{};  // fast path: cells of σs/2 × σr/2, interpolation compensated

  // The paper's mapping: contrast 5 over the base's min and max, no floor, no smoothing.
  static DurandParams paper() {
    DurandParams p;
    p.contrast = 5, p.robust_range = false, p.robust_low_percentile = 0.5;
    p.robust_high_percentile = 99.5, p.base_floor_stops = 0, p.noise_snr = 0;
    return p;
  }
};

// Applies the operator to straight-alpha RGB(A) (see operator.h); NaN/Inf must have been fixed
// (bad_pixels.h). Pixels with I <= 0 have no logarithm: they take no part in the filter or the
// base range, and come out black. Parameters reported (keys "durand:..."): lumWeights,
// sigmaSpatial (pixels, as used), sigmaSpatialFraction, sigmaRange, contrast, path (exact|grid),
// exactWindow or gridSpatialCell/gridRangeCell/gridCompensate, baseRange (min-max|percentiles),
// robustLow/robustHigh (percentiles mode), baseMin, baseMax (log10 of the base's range ends),
// gamma (the compression factor), baseFloorStops, baseFloorPercentile, noiseSnr, noiseByLevel, noiseSmoothed
// (pixels the noise smoothing changed), baseMinMeasured (the base's
// own low end; baseMin is the floor where it applies). Throws UserError on a non-RGB(A) image or a
// bad parameter.
ToneMapped durand(const Image& image, const DurandParams& params = {});
// Destination form (operator.h): `out` may be `image` itself; a buffer of the right size is reused.
Attributes durand(const Image& image, const DurandParams& params, Image& out);

// σs in pixels for an image of width × height.
double durand_sigma_spatial(const DurandParams& params, int width, int height);

}  // namespace darkroom
