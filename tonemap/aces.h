// ACES (Academy Color Encoding System) as games and real-time renderers show it: Stephen Hill's
// fit of the ACES 1.0 Reference Rendering Transform followed by the sRGB Output Device Transform
// (the "ACESFitted" of MJP's and David Neubelt's BakingLab, 2016). A display view transform of
// scene-linear Rec.709 input (see view_transform.h): Rec.709 to ACES AP1 with the RRT's
// saturation, a rational fit of the RRT+ODT tone curve per channel, back to Rec.709 with the
// ODT's saturation, clamped to [0, 1]. (Narkowicz's 2015 curve is a cheaper fit of the same
// transforms, on luminance only; Hill's keeps the matrices, so its hues match ACES better.)
#pragma once

#include "common/image.h"
#include "tonemap/operator.h"
#include "tonemap/view_transform.h"

namespace darkroom {

struct AcesParams : ViewTransformParams {};

// Hill's fit on one linear Rec.709 colour (negative components taken as 0); display-linear
// Rec.709 in [0, 1] out.
void aces_pixel(const float in[3], float out[3]);

// Applies the transform. Parameters reported: "aces:exposure" (stops), "aces:fit" ("Hill").
// Throws UserError on a non-RGB(A) image or a non-finite exposure.
ToneMapped aces(const Image& image, const AcesParams& params = {});
// Destination form (see operator.h): writes into `out`, which may be `image` itself.
Attributes aces(const Image& image, const AcesParams& params, Image& out);

}  // namespace darkroom
