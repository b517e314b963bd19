// Khronos PBR Neutral. See pbr_neutral.h.
#include "tonemap/pbr_neutral.h"

#include <algorithm>

namespace darkroom {

namespace {
// The specification's constants: F90, the Fresnel reflectance at normal incidence of IoR 1.5;
// Ks = 0.8 − F90, where highlight compression starts; Kd, the speed of desaturation.
constexpr float kF90 = 0.04f, kStart = 0.8f - kF90, kDesaturation = 0.15f;
}  // namespace

void pbr_neutral_pixel(const float in[3], float out[3]) {
  const float c[3] = {std::max(in[0], 0.0f), std::max(in[1], 0.0f), std::max(in[2], 0.0f)};
  // The offset f: x − x²/(4 F90) up to x = 2 F90, F90 above (a smooth toe that keeps black black).
  const float x = std::min({c[0], c[1], c[2]});
  const float f = x <= 2 * kF90 ? x - x * x / (4 * kF90) : kF90;
  const float p = std::max({c[0], c[1], c[2]}) - f;
  for (int i = 0; i < 3; ++i) out[i] = c[i] - f;
  if (p <= kStart) return;
  // Above the knee: the peak goes to p_n = 1 − (1 − Ks)² / (p + 1 − 2 Ks), the colour scaled with
  // it and mixed towards [p_n, p_n, p_n] by 1 − g, g = 1 / (Kd (p − p_n) + 1).
  const float pn = 1 - (1 - kStart) * (1 - kStart) / (p + 1 - 2 * kStart);
  const float g = 1 / (kDesaturation * (p - pn) + 1);
  for (int i = 0; i < 3; ++i) out[i] = out[i] * (pn / p) * g + pn * (1 - g);
}

Attributes pbr_neutral(const Image& image, const PbrNeutralParams& params, Image& out) {
  return apply_view_transform(image, params, "pbr-neutral", pbr_neutral_pixel, out);
}

ToneMapped pbr_neutral(const Image& image, const PbrNeutralParams& params) {
  ToneMapped result;
  result.parameters = pbr_neutral(image, params, result.image);
  return result;
}

}  // namespace darkroom
