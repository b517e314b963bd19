// The Khronos PBR Neutral tone mapper (Khronos Group 2024, "PBR Neutral" specification,
// KhronosGroup/ToneMapping): a display view transform of scene-linear Rec.709 input (see
// view_transform.h) that leaves base colours under the highlight knee as they are, less a small
// offset near black, and compresses the peak channel above it towards white.
#pragma once

#include "common/image.h"
#include "tonemap/operator.h"
#include "tonemap/view_transform.h"

namespace darkroom {

struct PbrNeutralParams : ViewTransformParams {};

// The specification's curve on one linear Rec.709 colour (negative components taken as 0, the
// specification's domain); the result is display-linear Rec.709 in [0, 1].
void pbr_neutral_pixel(const float in[3], float out[3]);

// Applies the transform. Parameters reported: "pbr-neutral:exposure" (stops). Throws UserError on
// a non-RGB(A) image or a non-finite exposure.
ToneMapped pbr_neutral(const Image& image, const PbrNeutralParams& params = {});
// Destination form (see operator.h): writes into `out`, which may be `image` itself.
Attributes pbr_neutral(const Image& image, const PbrNeutralParams& params, Image& out);

}  // namespace darkroom
