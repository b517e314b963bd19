// Display encodings. See display_encoding.h.
#include "tonemap/display_encoding.h"

#include <cmath>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"
#include "tonemap/fast_math.h"

namespace darkroom {

namespace {

inline float clamp01(float x) { return x > 0 ? (x < 1 ? x : 1.0f) : 0.0f; }  // NaN → 0

// c^p for c in [0, 1] as 2^(p log2 c) (fast_math.h: within 5e-7 of the exact power, a fraction of a
// code even at 16 bits). THE SCHEDULE of these per-sample functions: GCC 12 vectorises a loop
// around them only when no select follows a computation on the same condition, so the choices
// are blends with 0/1 factors computed up front (exact: x·1 + y·0 = x for finite y).
[[gnu::always_inline]] inline float pow01(float c, float p) {
  const float keep = c > 0 ? 1.0f : 0.0f;  // 0^p = 0
  const float safe = c > 0 ? c : 1.0f;
  return keep * fast::exp2(p * fast::log2(safe));
}

// The per-sample encodings, forced inline into the kernels (the public functions below wrap them).
[[gnu::always_inline]] inline float srgb_of(float x) {
  const float c = clamp01(x);
  const float curve = 1.055f * pow01(c, 1.0f / 2.4f) - 0.055f;
  const float linear = c <= 0.0031308f ? 1.0f : 0.0f;
  // 1.055f − 0.055f is 0.99999994f: keep white exactly white.
  const float white = c >= 1.0f ? 1.0f : 0.0f;
  const float encoded = linear * (12.92f * c) + (1.0f - linear) * curve;
  return (1.0f - white) * encoded + white;
}

[[gnu::always_inline]] inline float gamma_of(float x, float inverse_gamma) { return pow01(clamp01(x), inverse_gamma); }

// Drago 2003 sect. 4: slope·E for E <= start, else 1.099·E^(0.9/γ) − 0.099; clamped again since
// an explicit start/slope may leave [0, 1].
[[gnu::always_inline]] inline float drago_of(float x, float start, float slope, float exponent) {
  const float c = clamp01(x);
  const float curve = 1.099f * pow01(c, exponent) - 0.099f;
  const float linear = c <= start ? 1.0f : 0.0f;
  return clamp01(linear * (slope * c) + (1.0f - linear) * curve);
}

// Applies `encode` to every R, G, B sample of rows [y0, y1): a row is one flat run of samples;
// for RGBA the alpha samples are encoded too and then replaced by their original value.
template <typename Encode>
DARKROOM_PIXEL_KERNEL void encode_rows(Image& image, const Encode& encode, int y0, int y1) {
  const int width = image.width, channels = image.channels;
  for (int y = y0; y < y1; ++y) {
    float* p = image.pixels.data() + std::size_t(y) * width * channels;
    const int n = width * channels;
    if (channels == 3) {
      for (int i = 0; i < n; ++i) p[i] = encode(p[i]);
    } else {
      for (int i = 0; i < n; ++i) {
        const float original = p[i], encoded = encode(original);
        p[i] = (i & 3) == 3 ? original : encoded;
      }
    }
  }
}

template <typename Encode>
void encode_rgb(Image& image, const Encode& encode) {
  assert(image.channels == 3 || image.channels == 4);
  parallel_for_rows(image.height, [&](int y0, int y1) { encode_rows(image, encode, y0, y1); });
}

}  // namespace

DisplayEncoding parse_display_encoding(std::string_view text) {
  if (text == "srgb") return DisplayEncoding::srgb;
  if (text == "gamma") return DisplayEncoding::gamma;
  if (text == "linear") return DisplayEncoding::linear;
  if (text == "drago") return DisplayEncoding::drago;
  fail("display encoding '{}' is not one of srgb, gamma, linear, drago", text);
}

std::string_view to_string(DisplayEncoding encoding) {
  switch (encoding) {
    case DisplayEncoding::srgb: return "srgb";
    case DisplayEncoding::gamma: return "gamma";
    case DisplayEncoding::linear: return "linear";
    case DisplayEncoding::drago: return "drago";
  }
  return "?";
}

DragoTransfer resolve_drago_transfer(const DisplayEncodingParams& params) {
  const double g = params.gamma;
  if (!(g > 0 && std::isfinite(g))) fail("--gamma must be > 0 (got {})", g);
  DragoTransfer t{g, 0.018, 4.5};
  if (g >= 2.1) {
    t.start = 0.018 / ((g - 2) * 7.5);
    t.slope = 4.5 * ((g - 2) * 7.5);
  } else if (g <= 1.9) {
    t.start = 0.018 * ((2 - g) * 7.5);
    t.slope = 4.5 / ((2 - g) * 7.5);
  }
  if (params.start) {
    if (!(*params.start > 0 && *params.start < 1)) fail("--drago-start must be in (0, 1) (got {})", *params.start);
    t.start = *params.start;
    // Continuous at start unless a slope is given too.
    t.slope = (1.099 * std::pow(t.start, 0.9 / g) - 0.099) / t.start;
  }
  if (params.slope) t.slope = *params.slope;
  if (!(t.slope >= 0 && std::isfinite(t.slope))) fail("--drago-slope must be >= 0 (got {})", t.slope);
  return t;
}

float encode_srgb(float x) { return srgb_of(x); }

float encode_gamma(float x, float inverse_gamma) { return gamma_of(x, inverse_gamma); }

float encode_drago(float x, const DragoTransfer& t) {
  return drago_of(x, float(t.start), float(t.slope), float(0.9 / t.gamma));
}

void encode_display(Image& image, const DisplayEncodingParams& params) {
  assert(image.channels >= 3);
  switch (params.encoding) {
    case DisplayEncoding::srgb: encode_rgb(image, [](float v) { return srgb_of(v); }); break;
    case DisplayEncoding::gamma: {
      if (!(params.gamma > 0 && std::isfinite(params.gamma))) fail("--gamma must be > 0 (got {})", params.gamma);
      const float inv = float(1.0 / params.gamma);
      encode_rgb(image, [inv](float v) { return gamma_of(v, inv); });
      break;
    }
    case DisplayEncoding::linear: encode_rgb(image, [](float v) { return clamp01(v); }); break;
    case DisplayEncoding::drago: {
      const DragoTransfer t = resolve_drago_transfer(params);
      const float start = float(t.start), slope = float(t.slope), exponent = float(0.9 / t.gamma);
      encode_rgb(image, [=](float v) { return drago_of(v, start, slope, exponent); });
      break;
    }
  }
}

Attributes display_encoding_attributes(const DisplayEncodingParams& params) {
  Attributes a;
  a["encoding"] = std::string(to_string(params.encoding));
  if (params.encoding == DisplayEncoding::gamma) a["encoding:gamma"] = params.gamma;
  if (params.encoding == DisplayEncoding::drago) {
    const DragoTransfer t = resolve_drago_transfer(params);
    a["encoding:gamma"] = t.gamma;
    a["encoding:start"] = t.start;
    a["encoding:slope"] = t.slope;
  }
  return a;
}

}  // namespace darkroom
