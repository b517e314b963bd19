#include "renderer/bsdf/microfacet.h"

#include <cmath>

namespace darkroom {

namespace {

constexpr double kSqrtPi = 1.7724538509055160273;

// tan^2 of v's angle to z, stretched by the alphas: (au^2 vx^2 + av^2 vy^2) / vz^2.
float stretched_tan2(const Microfacet& d, const V3f& v) {
  float xy = d.alpha_u * d.alpha_u * v.x * v.x + d.alpha_v * d.alpha_v * v.y * v.y;
  return xy / (v.z * v.z);
}

// The inverse of erf on (-1, 1): Giles 2010's single-precision approximation ("Approximating
// the erfinv function", GPU Computing Gems) as a start, then Newton steps on erf in double.
double erf_inverse(double y) {
  y = std::clamp(y, -1 + 1e-15, 1 - 1e-15);
  double w = -std::log((1 - y) * (1 + y)), x;
  if (w < 5) {
    w -= 2.5;
    x = 2.81022636e-08;
    for (double c : {3.43273939e-07, -3.5233877e-06, -4.39150654e-06, 0.00021858087, -0.00125372503,
                     -0.00417768164, 0.246640727, 1.50140941})
      x = c + x * w;
  } else {
    w = std::sqrt(w) - 3;
    x = -0.000200214257;
    for (double c : {0.000100950558, 0.00134934322, -0.00367342844, 0.00573950773, -0.0076224613,
                     0.00943887047, 1.00167406, 2.83297682})
      x = c + x * w;
  }
  x *= y;
  for (int i = 0; i < 2; ++i) x -= (std::erf(x) - y) / (2 / kSqrtPi * std::exp(-x * x));
  return x;
}

// Standard configuration (alpha = 1, w in the xz-plane at angle theta): slopes (sx, sy) of the
// visible normals m = (-sx, -sy, 1)/|.| have the density (1 - sx tan) exp(-sx^2 - sy^2) / pi
// over sx < cot, normalised by (1 + Lambda) cos (Heitz and d'Eon 2014, eq. 9). sy is an
// independent Gaussian of variance 1/2; sx has the CDF
//   C(x) = sqrt(pi)/2 (1 + erf x) + tan/2 exp(-x^2),  x <= cot,
// inverted here by Newton's method kept inside a bisection bracket.
V2f beckmann_standard_slopes(double cos_theta, const V2f& u) {
  double sy = erf_inverse(2.0 * u.y - 1);
  double sin_theta = std::sqrt(std::max(0.0, 1 - cos_theta * cos_theta));
  if (sin_theta < 1e-7) return V2f(float(erf_inverse(2.0 * u.x - 1)), float(sy));
  double tan_theta = sin_theta / cos_theta, cot_theta = cos_theta / sin_theta;
  auto cdf = [&](double x) {
    return kSqrtPi / 2 * (1 + std::erf(x)) + tan_theta / 2 * std::exp(-x * x);
  };
  double target = double(u.x) * cdf(cot_theta);
  double lo = -7, hi = std::min(cot_theta, 7.0);
  double x = std::clamp(0.5 * (lo + hi), lo, hi);
  for (int i = 0; i < 60; ++i) {
    double value = cdf(x) - target;
    if (std::fabs(value) < 1e-12 * (target + 1e-300)) break;
    (value < 0 ? lo : hi) = x;
    double slope = (1 - x * tan_theta) * std::exp(-x * x);
    double next = slope > 0 ? x - value / slope : lo - 1;
    x = next > lo && next < hi ? next : 0.5 * (lo + hi);
    if (hi - lo < 1e-12) break;
  }
  return V2f(float(x), float(sy));
}

}  // namespace

Microfacet microfacet_at(const Roughness& r, const TextureCoords& uv) {
  Microfacet d;
  d.type = r.type;
  d.alpha_u = std::max(1e-4f, luminance(eval_texture(r.alpha_u, uv)));
  d.alpha_v = std::max(1e-4f, luminance(eval_texture(r.alpha_v, uv)));
  return d;
}

float microfacet_d(const Microfacet& d, const V3f& m) {
  if (m.z <= 0) return 0;
  const float x = m.x / d.alpha_u, y = m.y / d.alpha_v, z2 = m.z * m.z;
  float result;
  if (d.type == MicrofacetType::Beckmann) {
    result = std::exp(-(x * x + y * y) / z2) / (kPi * d.alpha_u * d.alpha_v * z2 * z2);
  } else {
    const float s = x * x + y * y + z2;
    result = 1 / (kPi * d.alpha_u * d.alpha_v * s * s);
  }
  return result * m.z > 1e-20f ? result : 0;
}

float smith_g1(const Microfacet& d, const V3f& v, const V3f& m) {
  // The back of a microfacet is never seen from the front side, and vice versa.
  if (dot(v, m) * v.z <= 0) return 0;
  const float tan2 = stretched_tan2(d, v);
  if (tan2 == 0) return 1;
  if (!std::isfinite(tan2)) return 0;
  if (d.type == MicrofacetType::Ggx) return 2 / (1 + std::sqrt(1 + tan2));
  const double a = 1 / std::sqrt(double(tan2));
  const double lambda = 0.5 * (std::erf(a) - 1) + std::exp(-a * a) / (2 * a * kSqrtPi);
  return float(1 / (1 + lambda));
}

V3f sample_visible_normal(const Microfacet& d, const V3f& w, const V2f& u) {
  if (d.type == MicrofacetType::Ggx) {
    // Heitz 2018, listing 1: the visible hemisphere of the stretched (alpha = 1) configuration,
    // a disk sample squeezed onto its projection, back-stretched.
    const V3f vh = normalize(V3f(d.alpha_u * w.x, d.alpha_v * w.y, w.z));
    const float len2 = vh.x * vh.x + vh.y * vh.y;
    const V3f t1 = len2 > 0 ? V3f(-vh.y, vh.x, 0) / std::sqrt(len2) : V3f(1, 0, 0);
    const V3f t2 = cross(vh, t1);
    const float r = std::sqrt(u.x), phi = 2 * kPi * u.y;
    const float p1 = r * std::cos(phi);
    const float s = 0.5f * (1 + vh.z);
    const float p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * r * std::sin(phi);
    const V3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
    return normalize(V3f(d.alpha_u * nh.x, d.alpha_v * nh.y, std::max(0.0f, nh.z)));
  }
  // Beckmann: stretch w, sample slopes in the standard configuration, rotate and unstretch.
  const V3f ws = normalize(V3f(d.alpha_u * w.x, d.alpha_v * w.y, w.z));
  const float sin_t = std::sqrt(ws.x * ws.x + ws.y * ws.y);
  const float cos_phi = sin_t > 0 ? ws.x / sin_t : 1, sin_phi = sin_t > 0 ? ws.y / sin_t : 0;
  const V2f s = beckmann_standard_slopes(ws.z, u);
  const float sx = (cos_phi * s.x - sin_phi * s.y) * d.alpha_u;
  const float sy = (sin_phi * s.x + cos_phi * s.y) * d.alpha_v;
  return normalize(V3f(-sx, -sy, 1));
}

float visible_normal_pdf(const Microfacet& d, const V3f& w, const V3f& m) {
  if (w.z <= 0) return 0;
  return smith_g1(d, w, m) * std::max(0.0f, dot(w, m)) * microfacet_d(d, m) / w.z;
}

}  // namespace darkroom
