// AgX, Troy Sobotka's picture formation (the SB2383 configuration, 2023) with the parameters of
// Blender 4's "AgX" view (Eary Chow's AgX_LUT_Gen, which bakes it into Blender's LUTs), evaluated
// analytically instead of through a 3-D LUT. A display view transform of scene-linear Rec.709
// input (see view_transform.h). Per pixel:
//   1. Rec.709 → Rec.2020 (the working primaries); negative components taken as 0, where
//      Blender's lower guard rail is the identity;
//   2. the inset matrix (SB2383 with rotate [3, −1, −2], inset [0.4, 0.22, 0.13]);
//   3. per channel: log2 encoding over −10 … +6.5 stops around 0.18 (clamped to Blender's LUT
//      domain, −10 … +15 stops), the tunable sigmoid of Jed Smith through (0, 0), the pivot
//      (10/16.5, 0.18^(1/2.4)) with slope 2.4, and (1, 1), toe and shoulder powers 1.5, then the
//      power 2.4 back to linear — so 0.18 grey maps to 0.18 and +6.5 stops to 1;
//   4. 60% of the hue before step 3 restored (HSV hue mixed along the shorter arc; Blender mixes
//      the hue values linearly, which differs only for hues either side of red);
//   5. the outset matrix (the inverse of SB2383's rotate [0, 0, 0], inset [0.4, 0.22, 0.04]);
//   6. Rec.2020 → Rec.709, clipped to [0, 1] (Blender's sRGB view keeps the luminance of colours
//      outside Rec.709 with an upper guard rail instead; clipping differs only for them).
#pragma once

#include "common/image.h"
#include "tonemap/operator.h"
#include "tonemap/view_transform.h"

namespace darkroom {

struct AgxParams : ViewTransformParams {
  bool exact = false;  // true: step 3's curve evaluated per channel, not from its table (agx.cpp)
};

// The per-channel curve of step 3 on a log2-encoded value x in [0, 25/16.5]: the sigmoid's
// output, before the power 2.4.
double agx_sigmoid(double x);

// Step 3's curve after the log2 encoding, power 2.4 included: evaluated (exact) or from the fast
// path's table.
double agx_formation(double x, bool exact);

// Steps 1–6 on one linear Rec.709 colour; display-linear Rec.709 in [0, 1] out. `exact`: the
// reference path (see agx_formation).
void agx_pixel(const float in[3], float out[3], bool exact = true);

// Applies the transform. Parameters reported: "agx:exposure" (stops), "agx:evaluation" ("table"
// or "direct"). Throws UserError on a
// non-RGB(A) image or a non-finite exposure.
ToneMapped agx(const Image& image, const AgxParams& params = {});
// Destination form (see operator.h): writes into `out`, which may be `image` itself.
Attributes agx(const Image& image, const AgxParams& params, Image& out);

}  // namespace darkroom
