// What every tone-mapping operator returns, and the pieces all of them share.
//
// Contract (the CLI and the local operators code against it): an operator is a pure function on
// a float image with channels "R","G","B" or "R","G","B","A" holding *straight* (unassociated)
// colour; it returns display-linear values (before display encoding, see display_encoding.h) in
// an image of the same size, windows, channel names and attributes, with alpha copied unchanged,
// plus every parameter it actually used — including the ones it computed — under keys
// "<operator>:<name>" for the output's metadata. No file I/O, no printing; user errors throw
// darkroom::UserError (common/error.h).
//
// Each operator has a result form, `ToneMapped op(const Image&, const Params&)`, and a destination
// form, `Attributes op(const Image& in, const Params&, Image& out)`, where `out` may be `in`
// itself (in place) and a buffer of the right size is reused: fresh memory is slow to fault in
// (≈0.45 s per 64 MB on our 2-core VMs), so a batch or an in-place call skips that cost.
#pragma once

#include <algorithm>
#include <span>
#include <string_view>
#include <type_traits>

#include "common/image.h"
#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/luminance.h"

namespace darkroom {

struct ToneMapped {
  Image image;            // display-linear, same layout as the input
  Attributes parameters;  // e.g. "reinhard:key" -> 0.18, "reinhard:logAverage" -> 0.034
};

// Throws UserError("<op>: ...") unless `image` has channels R,G,B or R,G,B,A.
void require_colour_image(const Image& image, std::string_view op);

// Makes `out` an image of in's size, channels, windows and attributes (nothing when &out == &in),
// keeping its pixel buffer when that already has the right size.
void prepare_output(const Image& in, Image& out);

// The colour step of Reinhard 2002 and Drago 2003 ("RGB scaled by Ld/Lw"): out = in.RGB · ratio[i]
// for pixel i, alpha copied, windows/names/attributes copied. `ratio` holds Ld/Lw per pixel in
// row-major order; operators compute it without dividing by Lw so black stays black (no 0/0).
Image scale_colour(const Image& in, std::span<const float> ratio);

// The most pixels a block-form ratio (scale_colour_by_luminance) is given at once.
inline constexpr int kRatioBlock = 1024;

// The colour step on one run of n pixels of `channels` (3 or 4) interleaved samples:
// dst.RGB = src.RGB · ratio[i], alpha copied; dst may be src. Eight RGB pixels at a time
// (luminance.h's lanes), for the kernels to inline.
[[gnu::always_inline]] inline void scale_pixels(const float* src, const float* ratio, float* dst, int n, int channels) {
  int i = 0;
  if (channels == 3) {
    for (; i + 8 <= n; i += 8) {
      const lanes::f8 ratios = lanes::load(ratio + i);
      for (int part = 0; part < 3; ++part)
        lanes::store(dst + 3 * i + 8 * part, lanes::load(src + 3 * i + 8 * part) * lanes::spread(ratios, part));
    }
  }
  for (; i < n; ++i) {
    const std::size_t p = std::size_t(i) * std::size_t(channels);
    dst[p + 0] = src[p + 0] * ratio[i];
    dst[p + 1] = src[p + 1] * ratio[i];
    dst[p + 2] = src[p + 2] * ratio[i];
    if (channels == 4) dst[p + 3] = src[p + 3];  // alpha passes through
  }
}

// Rows [y0, y1) of scale_colour_by_luminance: the pixel math, compiled for the CPU's vector
// width (common/simd.h). THE SCHEDULE: gather Lw, map it over a contiguous buffer (the
// vectorised part), scale.
template <typename Ratio>
DARKROOM_PIXEL_KERNEL void scale_colour_rows(const Image& in, const LuminanceWeights& weights, Image& out,
                                             const Ratio& ratio, int y0, int y1) {
  constexpr int kBlock = kRatioBlock;
  const int width = in.width, channels = in.channels;
  float r[kBlock];
  for (int y = y0; y < y1; ++y) {
    for (int x0 = 0; x0 < width; x0 += kBlock) {
      const int n = std::min(kBlock, width - x0);
      const std::size_t first = (std::size_t(y) * width + x0) * channels;
      const float* src = in.pixels.data() + first;
      float* dst = out.pixels.data() + first;
      luminance_block(src, channels, std::size_t(n), weights, r);
      if constexpr (std::is_invocable_v<const Ratio&, float*, int>) {
        ratio(r, n);
      } else {
        for (int i = 0; i < n; ++i) r[i] = ratio(r[i]);
      }
      scale_pixels(src, r, dst, n, channels);
    }
  }
}

// The same with the ratio computed on the fly from each pixel's luminance: out.RGB = in.RGB ·
// ratio(Lw), alpha copied; `out` must be prepared (prepare_output) and may be `in`. One fused
// pass, no luminance plane. `ratio` is either float(float Lw), or, in block form,
// void(float* values, int n) replacing n <= kRatioBlock luminances by their ratios (for math
// that vectorises better as several loops; mark it always_inline so that it joins the kernel's
// clones). Either should be branch-free (selects only) so that it vectorises.
template <typename Ratio>
void scale_colour_by_luminance(const Image& in, const LuminanceWeights& weights, Image& out, Ratio&& ratio) {
  parallel_for_rows(in.height, [&](int y0, int y1) { scale_colour_rows(in, weights, out, ratio, y0, y1); });
}

}  // namespace darkroom
