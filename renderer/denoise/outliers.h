// Pixels of one half that the filters must not spread: a firefly (one rare, huge sample) sits in
// one half only, far above both the other half at that pixel and its own half's neighbours. Any
// filter that averages it into its neighbours paints a blotch the size of the window; NFOR's
// weights do not stop it (the half that holds it is the one being filtered, the other half
// guides). So before filtering, such a pixel of half X takes the other half's value (and
// variance), and its excess over that value is put back at that pixel alone after filtering:
// it is neither spread nor lost (its share of the pixel's mean is kept, as the raw merge has it).
//
// The test, on luminance L (Rec. 709), with s^2 the variance of the halves' difference averaged
// over the 8 neighbours (a firefly inflates its own pixel's variance, from the moments as much
// as from the halves, so that cannot be the yardstick; the mean rather than the median, so that
// the sparse lit samples of a dark region, which are its signal, count as its noise):
//   L(X_p) - L(Y_p) > t * s   and   L(X_p) - median of its neighbours' L(X) > t * s.
#pragma once

#include "renderer/denoise/buffer.h"

namespace darkroom::denoise {

inline constexpr float kOutlierThreshold = 10.0f;  // t: standard errors

// 1 where half x's pixel is an outlier, else 0. `usable`: pixels usable in both halves (only
// those are tested).
Buffer find_outliers(const Buffer& x, const Buffer& x_variance, const Buffer& y,
                     const Buffer& y_variance, const Buffer& usable,
                     float threshold = kOutlierThreshold);

}  // namespace darkroom::denoise
