#include "tonemap/radiance_series.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "tonemap/display_encoding.h"

namespace darkroom {

namespace {

double rec709_luminance(const float* p) {
  return 0.2126 * double(p[0]) + 0.7152 * double(p[1]) + 0.0722 * double(p[2]);
}

Image clamped(const Image& rgb) {
  Image out = rgb;
  for (float& v : out.pixels) v = std::isfinite(v) ? std::clamp(v, 0.0f, 1.0f) : 0.0f;
  return out;
}

}  // namespace

Image rgb_channels(const Image& render) {
  const int r = render.channel_index("R"), g = render.channel_index("G"),
            b = render.channel_index("B");
  if (r < 0 || g < 0 || b < 0) fail("the render has no R, G and B channels");
  Image out = Image::rgb(render.width, render.height);
  for (std::size_t i = 0; i < render.pixel_count(); ++i) {
    const float* p = render.pixels.data() + i * render.channels;
    out.pixels[3 * i] = p[r];
    out.pixels[3 * i + 1] = p[g];
    out.pixels[3 * i + 2] = p[b];
  }
  return out;
}

Image srgb_picture(const Image& display_linear) {
  Image out = display_linear;
  encode_display(out, DisplayEncodingParams{});
  return out;
}

HalvesNoise halves_noise(const Image& in_a, const Image& in_b, const Image& out_a,
                         const Image& out_b) {
  HalvesNoise n;
  double in_sq = 0, out_sq = 0;
  for (std::size_t i = 0; i < in_a.pixel_count(); ++i) {
    const double la = rec709_luminance(&in_a.pixels[3 * i]), lb = rec709_luminance(&in_b.pixels[3 * i]);
    const double ya = rec709_luminance(&out_a.pixels[3 * i]), yb = rec709_luminance(&out_b.pixels[3 * i]);
    if (!(la > 0 && lb > 0 && ya >= 1e-3 && ya <= 0.99 && yb >= 1e-3 && yb <= 0.99)) continue;
    const double d_in = std::log(la / lb), d_out = std::log(ya / yb);
    in_sq += d_in * d_in;
    out_sq += d_out * d_out;
    ++n.pixels;
  }
  if (n.pixels > 0 && in_sq > 0) {
    n.input_noise = std::sqrt(in_sq / double(n.pixels));
    n.output_noise = std::sqrt(out_sq / double(n.pixels));
    n.gain = n.output_noise / n.input_noise;
  }
  return n;
}

std::vector<OperatorSeries> run_radiance_series(const std::vector<SeriesRender>& series,
                                                const OperatorSettings& settings) {
  std::vector<OperatorSeries> result;
  auto add = [&](const std::string& name, auto&& map) {
    OperatorSeries s;
    s.name = name;
    std::vector<Image> encoded;
    for (const SeriesRender& r : series) {
      const Image full = rgb_channels(r.full), a = rgb_channels(r.half_a), b = rgb_channels(r.half_b);
      if (a.width != full.width || b.width != full.width || a.height != full.height ||
          b.height != full.height)
        fail("radiance {}: the halves and the full render differ in size", r.radiance);
      s.pictures.push_back(map(full));
      encoded.push_back(srgb_picture(s.pictures.back()));
      s.noise.push_back(halves_noise(a, b, map(a), map(b)));
    }
    for (std::size_t i = 0; i + 1 < encoded.size(); ++i)
      s.steps.push_back(compare_display(encoded[i], encoded[i + 1]));
    result.push_back(std::move(s));
  };
  add("raw", [](const Image& rgb) { return clamped(rgb); });
  for (ToneOperator op : all_operators())
    add(std::string(to_string(op)), [&](const Image& rgb) {
      Image picture = rgb;
      apply_operator(op, picture, settings);
      return picture;
    });
  return result;
}

}  // namespace darkroom
