// What the three display view transforms (agx.h, pbr_neutral.h, aces.h) share. Unlike the
// tone-mapping operators they estimate nothing from the image: each is a fixed curve from
// scene-linear Rec.709 RGB, where 0.18 is middle grey and 1.0 a diffuse white, to display-linear
// Rec.709 RGB in [0, 1], as renderers and game engines apply them. The only control is the
// exposure: the input is multiplied by 2^stops first (0: the values as they are). A photograph of
// arbitrary scale, or a render lit dimmer or brighter than that, needs its exposure set.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "common/error.h"
#include "common/image.h"
#include "common/parallel.h"
#include "tonemap/operator.h"

namespace darkroom {

struct ViewTransformParams {
  double exposure_stops = 0;  // the input is multiplied by 2^exposure_stops
};

// Help text for the CLI's exposure option.
inline constexpr const char* kViewExposureHelp =
    "exposure of the view transforms agx, pbr-neutral and aces, in stops: the scene-linear input "
    "is multiplied by 2^stops before the curve (they estimate no key: 0 keeps the values as they "
    "are, 0.18 being middle grey)";

// Throws UserError("<op>: ...") unless the exposure is finite.
inline void require_finite_exposure(const ViewTransformParams& params, const char* op) {
  if (!std::isfinite(params.exposure_stops)) fail("{}: --view-exposure must be finite (got {})", op, params.exposure_stops);
}

// out.RGB = fn(2^stops · in.RGB) per pixel, alpha copied; `fn(const float in[3], float out[3])`.
// `out` may be `in` (in place), and is prepared here (prepare_output).
template <typename Fn>
void map_pixels(const Image& in, const ViewTransformParams& params, Image& out, Fn&& fn) {
  prepare_output(in, out);
  const float gain = float(std::exp2(params.exposure_stops));
  const int width = in.width, channels = in.channels;
  parallel_for_rows(in.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        const std::size_t p = (std::size_t(y) * width + x) * channels;
        const float rgb[3] = {in.pixels[p] * gain, in.pixels[p + 1] * gain, in.pixels[p + 2] * gain};
        float mapped[3];
        fn(rgb, mapped);
        std::copy_n(mapped, 3, &out.pixels[p]);
        if (channels == 4) out.pixels[p + 3] = in.pixels[p + 3];
      }
  });
}

// The destination form of a view transform named `op` whose curve is `pixel`: checks the image
// and the exposure, maps every pixel, returns "<op>:exposure".
template <typename Pixel>
Attributes apply_view_transform(const Image& image, const ViewTransformParams& params, const char* op, Pixel&& pixel,
                                Image& out) {
  require_colour_image(image, op);
  require_finite_exposure(params, op);
  map_pixels(image, params, out, pixel);
  return {{std::string(op) + ":exposure", params.exposure_stops}};
}

}  // namespace darkroom
