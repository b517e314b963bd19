// Drago, Myszkowski, Annen, Chiba 2003, "Adaptive Logarithmic Mapping For Displaying High
// Contrast Scenes" (Eurographics), eq. 4 with the world adaptation luminance of section 3.
// The paper's own display transfer (its modified Rec.709 gamma) is in display_encoding.h.
#pragma once

#include "common/image.h"
#include "tonemap/luminance.h"
#include "tonemap/operator.h"

namespace darkroom {

struct DragoParams {
  LuminanceWeights weights = kDragoWeights;  // 20/61, 40/61, 1/61 (the report's for this operator)
  double bias = 0.85;                        // b of the bias function, in (0, 1]; sect. 3.2
  double ld_max = 100.0;                     // Ld_max, display maximum luminance in cd/m²
  double exposure = 1.0;                     // multiplies Lw/Lwa and Lwmax/Lwa; sect. 3.3
  double delta = kLogAverageDelta;           // δ of the log-average Lwa (see luminance.h)
  bool exact = false;  // true: eq. 4 evaluated at every pixel (the reference path), not tabulated
};

// Fast path: eq. 4's ratio Ld/Lw depends on Lw alone, so it is evaluated at 1024 nodes per
// octave between the image's smallest positive and largest luminance and interpolated linearly
// (drago.cpp); images whose range does not suit a table (denormal luminances, > 128 stops) and
// `exact` evaluate eq. 4 at every pixel. Measured, table against direct (drago_test.cpp): largest
// relative difference of the output 6.3e-7 over a 60-stop ramp (biases 0.5, 0.85, 1; tested at
// 1e-6). Cost in place on hdrgen's 4096² sky (2 cores): 19.4 ms with the table, 28.1 ms direct,
// against 4.65 ms for a parallel copy of the image.
//
// Applies the operator. Parameters reported (keys "drago:..."): lumWeights, bias, Ldmax, exposure,
// logAverage (Lwa), Lwmax (largest world luminance), delta, evaluation ("table" or "direct"). Throws UserError on a non-RGB(A) image
// or a parameter out of range.
ToneMapped drago(const Image& image, const DragoParams& params = {});
// Destination form (see operator.h): writes into `out`, which may be `image` itself.
Attributes drago(const Image& image, const DragoParams& params, Image& out);

}  // namespace darkroom
