#include "renderer/bsdf/fresnel.h"

#include <cmath>

namespace darkroom {

DielectricFresnel fresnel_dielectric(float cos_i, float eta) {
  DielectricFresnel f;
  const bool outside = cos_i >= 0;
  f.eta_it = outside ? eta : 1 / eta;
  f.eta_ti = outside ? 1 / eta : eta;
  // Snell's law: sin_t = sin_i * eta_ti.
  const float cos_t2 = 1 - (1 - cos_i * cos_i) * f.eta_ti * f.eta_ti;
  const float ci = std::fabs(cos_i);
  const float ct = std::sqrt(std::max(0.0f, cos_t2));
  if (eta == 1) {
    f.reflectance = 0;
  } else if (ci == 0 || cos_t2 <= 0) {
    f.reflectance = 1;  // grazing, or total internal reflection
  } else {
    const float r_s = (ci - f.eta_it * ct) / (ci + f.eta_it * ct);
    const float r_p = (ct - f.eta_it * ci) / (ct + f.eta_it * ci);
    f.reflectance = 0.5f * (r_s * r_s + r_p * r_p);
  }
  f.cos_t = outside ? -ct : ct;
  return f;
}

float fresnel_conductor(float cos_i, float eta, float k) {
  const float c2 = cos_i * cos_i, s2 = 1 - c2, s4 = s2 * s2;
  // eta^2 - k^2 - sin^2 and a^2 + b^2 = |(eta + ik)^2 - sin^2|.
  const float t = eta * eta - k * k - s2;
  const float a2_plus_b2 = std::sqrt(std::max(0.0f, t * t + 4 * eta * eta * k * k));
  const float a = std::sqrt(std::max(0.0f, 0.5f * (a2_plus_b2 + t)));
  const float t1 = a2_plus_b2 + c2, t2 = 2 * cos_i * a;
  const float r_s = (t1 - t2) / (t1 + t2);
  const float t3 = a2_plus_b2 * c2 + s4, t4 = t2 * s2;
  const float r_p = r_s * (t3 - t4) / (t3 + t4);
  return 0.5f * (r_s + r_p);
}

Color fresnel_conductor(float cos_i, const Color& eta, const Color& k) {
  return Color(fresnel_conductor(cos_i, eta.x, k.x), fresnel_conductor(cos_i, eta.y, k.y),
               fresnel_conductor(cos_i, eta.z, k.z));
}

double fresnel_diffuse_reflectance(double eta) {
  // Midpoint rule in mu = cos; F is smooth except at the critical angle (eta < 1), where
  // 20000 intervals keep the error below 1e-7.
  const int n = 20000;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    double mu = (i + 0.5) / n;
    sum += fresnel_dielectric(float(mu), float(eta)).reflectance * mu;
  }
  return 2 * sum / n;
}

}  // namespace darkroom
