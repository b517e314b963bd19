#include "renderer/color.h"

#include <algorithm>
#include <cmath>

namespace darkroom {

float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

Color srgb_to_linear(const Color& c) {
  return Color(srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z));
}

namespace {

// One piecewise Gaussian lobe of the Wyman et al. fit: different widths left and right of mu.
double lobe(double x, double mu, double sigma_left, double sigma_right) {
  double t = (x - mu) / (x < mu ? sigma_left : sigma_right);
  return std::exp(-0.5 * t * t);
}

// XYZ -> linear sRGB (Rec. 709 primaries, D65 white), IEC 61966-2-1.
Color xyz_to_linear_srgb(const V3f& xyz) {
  return Color(3.2404542f * xyz.x - 1.5371385f * xyz.y - 0.4985314f * xyz.z,
               -0.9692660f * xyz.x + 1.8760108f * xyz.y + 0.0415560f * xyz.z,
               0.0556434f * xyz.x - 0.2040259f * xyz.y + 1.0572252f * xyz.z);
}

// Integrates value(lambda) against the matching functions over 360..830 nm in 1 nm steps.
template <typename Fn>
V3f integrate_xyz(Fn&& value) {
  double x = 0, y = 0, z = 0;
  for (int l = 360; l <= 830; ++l) {
    V3f bar = cie_xyz_bar(float(l));
    double v = value(float(l));
    x += v * bar.x;
    y += v * bar.y;
    z += v * bar.z;
  }
  return V3f(float(x), float(y), float(z));
}

}  // namespace

V3f cie_xyz_bar(float wavelength) {
  double l = wavelength;
  double x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
             0.065 * lobe(l, 501.1, 20.4, 26.2);
  double y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
  double z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
  return V3f(float(x), float(y), float(z));
}

Color spectrum_to_rgb(const std::vector<std::pair<float, float>>& s) {
  auto value = [&](float l) -> float {
    if (s.empty() || l < s.front().first || l > s.back().first) return 0;
    for (std::size_t i = 1; i < s.size(); ++i) {
      if (l <= s[i].first) {
        float span = s[i].first - s[i - 1].first;
        float t = span > 0 ? (l - s[i - 1].first) / span : 1;
        return s[i - 1].second * (1 - t) + s[i].second * t;
      }
    }
    return s.back().second;
  };
  if (s.size() == 1) return Color(s[0].second);
  static const Color white = xyz_to_linear_srgb(integrate_xyz([](float) { return 1.0f; }));
  Color rgb = xyz_to_linear_srgb(integrate_xyz(value));
  return Color(rgb.x / white.x, rgb.y / white.y, rgb.z / white.z);
}

Color spectrum_to_rgb_mitsuba3(const std::vector<std::pair<float, float>>& s, bool bounded,
                               bool* clamped) {
  if (clamped) *clamped = false;
  if (s.empty()) return Color(0);
  if (s.size() == 1) return Color(s[0].second);
  auto value = [&](float l) -> float {
    if (l < s.front().first || l > s.back().first) return 0;
    for (std::size_t i = 1; i < s.size(); ++i)
      if (l <= s[i].first) {
        float span = s[i].first - s[i - 1].first;
        float t = span > 0 ? (l - s[i - 1].first) / span : 1;
        return s[i - 1].second * (1 - t) + s[i].second * t;
      }
    return s.back().second;
  };
  static const float white_y = integrate_xyz([](float) { return 1.0f; }).y;
  Color rgb = xyz_to_linear_srgb(integrate_xyz(value) / white_y);
  for (int c = 0; c < 3; ++c) {
    const float limited = bounded ? std::clamp(rgb[c], 0.0f, 1.0f) : std::max(rgb[c], 0.0f);
    if (clamped && limited != rgb[c]) *clamped = true;
    rgb[c] = limited;
  }
  return rgb;
}

}  // namespace darkroom
