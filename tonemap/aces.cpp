// Stephen Hill's ACES fit. See aces.h.
#include "tonemap/aces.h"

#include <algorithm>

namespace darkroom {

namespace {

// sRGB (Rec.709) → XYZ → D65-to-D60 → AP1, times the RRT's saturation matrix (Hill's, rows).
constexpr float kInput[3][3] = {{0.59719f, 0.35458f, 0.04823f},
                                {0.07600f, 0.90834f, 0.01566f},
                                {0.02840f, 0.13383f, 0.83777f}};
// The ODT's saturation matrix, then AP1 → XYZ → D60-to-D65 → sRGB (Hill's, rows).
constexpr float kOutput[3][3] = {{1.60475f, -0.53108f, -0.07367f},
                                 {-0.10208f, 1.10813f, -0.00605f},
                                 {-0.00327f, -0.07276f, 1.07602f}};

// Hill's rational fit of the RRT+ODT tone curve on one AP1 channel.
float rrt_odt_fit(float v) {
  const float a = v * (v + 0.0245786f) - 0.000090537f;
  const float b = v * (0.983729f * v + 0.4329510f) + 0.238081f;
  return a / b;
}

void multiply(const float m[3][3], const float v[3], float out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
}

}  // namespace

void aces_pixel(const float in[3], float out[3]) {
  const float c[3] = {std::max(in[0], 0.0f), std::max(in[1], 0.0f), std::max(in[2], 0.0f)};
  float ap1[3];
  multiply(kInput, c, ap1);
  for (float& v : ap1) v = rrt_odt_fit(v);
  multiply(kOutput, ap1, out);
  for (int i = 0; i < 3; ++i) out[i] = std::clamp(out[i], 0.0f, 1.0f);
}

Attributes aces(const Image& image, const AcesParams& params, Image& out) {
  Attributes used = apply_view_transform(image, params, "aces", aces_pixel, out);
  used["aces:fit"] = std::string("Hill");
  return used;
}

ToneMapped aces(const Image& image, const AcesParams& params) {
  ToneMapped result;
  result.parameters = aces(image, params, result.image);
  return result;
}

}  // namespace darkroom
