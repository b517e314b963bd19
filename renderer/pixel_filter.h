// Mitsuba's reconstruction filters (<rfilter>: box, tent, gaussian, mitchell, catmullrom,
// lanczos; src/rfilters/ of Mitsuba 3 and 0.6), separable, f(x, y) = f(x) f(y), and how a camera
// sample uses them: filter importance sampling (Pharr, Jakob and Humphreys, "Physically Based
// Rendering", 4th ed., section 8.8: pbrt-v4's FilterSampler). A sample's offset from the pixel
// centre is drawn from a tabulated density p of |f| and carries the weight f / (p F), F the
// filter's integral; the pixel is the plain mean of its own samples' weighted radiance.
//
// Its expectation is the filtered image, the integral of f(o) L(p + o) over F, which is what
// Mitsuba's splatting (every sample added to the pixels within the radius with weight f, each
// pixel divided by its sum of weights) converges to. Unlike splatting, pixels stay independent
// (a sample belongs to one pixel) and a render in parts merges exactly; the noise differs:
// splatting shares each sample among neighbours (correlated pixels, less variance per pixel),
// importance sampling draws each pixel's own (independent pixels, more variance per pixel, and
// none from the weights of a positive filter beyond the table's resolution). Negative lobes
// (mitchell, catmullrom, lanczos) are sampled by |f| and carry the sign in the weight, so such
// pixels can be negative near hard edges, as Mitsuba's can.
#pragma once

#include <vector>

#include "renderer/math.h"

namespace darkroom {

struct PixelFilter {
  enum class Type { Box, Tent, Gaussian, Mitchell, CatmullRom, Lanczos };
  Type type = Type::Box;
  float radius = 0.5f;                 // support [-radius, radius] along each axis, in pixels
  float stddev = 0.5f;                 // gaussian (radius 4 stddev, as Mitsuba)
  float b = 1.0f / 3, c = 1.0f / 3;    // mitchell's B and C (catmullrom: 0 and 1/2)
  // The sampling table (make_pixel_filter): equal bins over the support, the density linear in
  // each between |f| at its ends (ends[2i], ends[2i + 1]), cdf the cumulative bin masses.
  std::vector<float> cdf, ends;
  float bin_mass_total = 0;  // the density's unnormalised integral (cdf's last entry)
  float integral = 1;        // the integral of f over the support (1-D)
  // Mitsuba's default box (radius 1/2): the sample position is the pixel corner plus u, weight 1,
  // exactly as without a filter.
  bool unit_box() const { return type == Type::Box && radius == 0.5f; }
};

// The filter with its sampling table; type and parameters as read from the scene.
PixelFilter make_pixel_filter(PixelFilter filter);
// f along one axis (Mitsuba's unnormalised filter function).
float eval_filter(const PixelFilter& filter, float x);

struct FilterSample {
  V2f offset{0, 0};  // from the pixel centre, in pixels
  float weight = 1;  // f(offset) / (pdf(offset) F^2)
};
FilterSample sample_filter(const PixelFilter& filter, const V2f& u);

}  // namespace darkroom
