#include "renderer/bsdf/principled_lobes.h"

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"

namespace darkroom::principled {

float schlick_weight(float cos) {
  const float m = std::clamp(1 - cos, 0.0f, 1.0f);
  return (m * m) * (m * m) * m;
}

Color schlick(const Color& r0, float cos_i, float eta) {
  const float eta_it = cos_i >= 0 ? eta : 1 / eta;
  float cos = std::fabs(cos_i);
  if (!(eta_it > 1)) {
    const float eta_ti = 1 / eta_it;
    cos = std::sqrt(std::max(0.0f, 1 - (1 - cos_i * cos_i) * eta_ti * eta_ti));
  }
  const float w = schlick_weight(cos);
  return r0 + (Color(1) - r0) * w;
}

Color tint(const Color& base_color) {
  const float lum = luminance(base_color);
  return lum > 0 ? base_color / lum : Color(1);
}

Microfacet specular_distribution(float roughness, float anisotropic) {
  const float r2 = roughness * roughness;
  const float aspect = std::sqrt(std::max(0.0f, 1 - 0.9f * anisotropic));
  Microfacet d;
  d.type = MicrofacetType::Ggx;
  d.alpha_u = std::max(0.001f, r2 / aspect);
  d.alpha_v = std::max(0.001f, r2 * aspect);
  return d;
}

float gtr1_d(float alpha, const V3f& m) {
  const float a2 = alpha * alpha, c2 = m.z * m.z;
  const float d = (a2 - 1) / (kPi * std::log(a2) * (1 + (a2 - 1) * c2));
  return d * m.z > 1e-20f ? d : 0;
}

V3f gtr1_sample(float alpha, const V2f& u) {
  // Inverting the CDF of m.z^2 under D(m) m.z (Burley 2012, eq. 5 with gamma = 1).
  const float a2 = alpha * alpha;
  const float c2 = (1 - std::pow(a2, 1 - u.y)) / (1 - a2);
  return spherical_direction(std::sqrt(std::max(0.0f, c2)), 2 * kPi * u.x);
}

float diffuse_shape(float cos_o, float cos_i, float cos_d, float roughness, float flatness) {
  const float fo = schlick_weight(cos_o), fi = schlick_weight(cos_i);
  const float lambert = (1 - 0.5f * fi) * (1 - 0.5f * fo);
  const float rr = 2 * roughness * cos_d * cos_d;
  const float retro = rr * (fo + fi + fo * fi * (rr - 1));
  if (flatness == 0) return lambert + retro;
  const float fss90 = rr / 2;
  const float fss = (1 + (fss90 - 1) * fo) * (1 + (fss90 - 1) * fi);
  const float subsurface = 1.25f * (fss * (1 / (cos_o + cos_i) - 0.5f) + 0.5f);
  return (lambert + retro) * (1 - flatness) + subsurface * flatness;
}

Color sheen_colour(const Color& base_color, float sheen_tint) {
  return Color(1) * (1 - sheen_tint) + tint(base_color) * sheen_tint;
}

}  // namespace darkroom::principled
