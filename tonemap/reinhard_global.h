// Reinhard, Stark, Shirley, Ferwerda 2002, "Photographic Tone Reproduction for Digital Images",
// the global operator (eqs. 1–4), with the automatic key and white point of Reinhard 2002,
// "Parameter Estimation for Photographic Tone Reproduction" (JGT 7(1)).
#pragma once

#include <optional>

#include "common/image.h"
#include "tonemap/luminance.h"
#include "tonemap/operator.h"

namespace darkroom {

struct ReinhardGlobalParams {
  LuminanceWeights weights = kReinhardWeights;  // Lw = 0.27 R + 0.67 G + 0.06 B (the report's)
  double key = 0.18;                            // a, eq. 2 ("middle grey"; 0.045 … 0.72 typical)
  // Lwhite of eq. 4, in *scaled* units (the L of eq. 2, like the paper's "smallest luminance
  // mapped to pure white"). Unset: the largest scaled luminance (so the brightest pixel maps to 1).
  std::optional<double> white;
  double delta = kLogAverageDelta;  // δ of eq. 1: 0 = black pixels left out (see luminance.h)
  // --auto: estimate key (and Lwhite unless `white` is set) as in the JGT paper; `key` is ignored.
  bool auto_estimate = false;
  // The robust Lmin and Lmax of the estimate: these percentiles (type 7, see percentiles()) of
  // the non-black luminances — black pixels have no log2. 1st/99th, as in e.g. HDRITools'
  // implementation of the JGT paper (which uses them for the key and the full min/max for Lwhite);
  // we use the same robust pair for both, so one hot pixel cannot set the white point either.
  double auto_low_percentile = 1.0;
  double auto_high_percentile = 99.0;
};

// Help text for the CLI's --auto option.
inline constexpr const char* kReinhardAutoHelp =
    "estimate key and Lwhite (Reinhard 2002, JGT 'Parameter Estimation for Photographic Tone "
    "Reproduction'): key = 0.18*4^((2*log2(Lavg)-log2(Lmin)-log2(Lmax))/(log2(Lmax)-log2(Lmin))), "
    "Lwhite = 1.5*2^(log2(Lmax)-log2(Lmin)-5) in scaled units, with Lmin/Lmax the 1st/99th "
    "percentiles of the non-black pixels' luminance";

// Applies the operator. Parameters reported (keys "reinhard:..."): lumWeights, key, Lwhite,
// logAverage, delta, Lmax (largest world luminance), auto (0/1), and with auto: Lmin, LmaxRobust,
// percentiles. Throws UserError on a non-RGB(A) image or a parameter out of range.
ToneMapped reinhard_global(const Image& image, const ReinhardGlobalParams& params = {});
// Destination form (see operator.h): writes into `out`, which may be `image` itself.
Attributes reinhard_global(const Image& image, const ReinhardGlobalParams& params, Image& out);

// The JGT estimate alone, from the log-average and the robust range (all world luminances > 0).
struct ReinhardAutoEstimate {
  double key;
  double white;  // scaled units
};
ReinhardAutoEstimate reinhard_auto_estimate(double log_average, double l_min, double l_max);

}  // namespace darkroom
