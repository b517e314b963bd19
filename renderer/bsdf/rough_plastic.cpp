// Mitsuba 3's `roughplastic` (roughplastic.cpp there): a rough dielectric coat's reflection
// F D G / (4 cos_o cos_i) plus a diffuse base seen through the coat,
//   rho / (1 - Fdr') / eta^2 T(cos_o) T(cos_i) / pi,
// where T(cos) is the coat's total rough transmittance from outside (single scattering) and
// Fdr' its hemispherical reflectance from inside (replacing the smooth plastic's Fdr), both
// integrated numerically over the visible normals once in prepare(). Like Mitsuba, the base's
// T ignores the coat's masking of the base and its energy is only close to balanced.
#include <cmath>

#include "renderer/bsdf/bsdf.h"
#include "renderer/bsdf/fresnel.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

constexpr int kTableSize = 64;  // Mitsuba's MI_ROUGH_TRANSMITTANCE_RES

float mean_of(const Texture& t) {
  Color m = texture_mean(t);
  return (m.x + m.y + m.z) / 3;
}

// Single-scattering transmittance (transmit = true) or reflectance of a rough dielectric
// interface of relative IOR eta, lit from the direction w (w.z > 0): the visible-normal integral
// of (1 - F) or F times G1 of the outgoing direction, on an n x n midpoint grid of the sampler's
// unit square (which the sampler maps onto the visible normals with their density).
double rough_interface_albedo(const Microfacet& d, const V3f& w, float eta, bool transmit, int n) {
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      V3f m = sample_visible_normal(d, w, V2f((i + 0.5f) / n, (j + 0.5f) / n));
      DielectricFresnel f = fresnel_dielectric(dot(w, m), eta);
      if (transmit) {
        V3f out = refract(w, m, f.cos_t, f.eta_ti);
        if (out.z < 0) sum += (1 - f.reflectance) * smith_g1(d, normalize(out), m);
      } else {
        V3f out = reflect(w, m);
        if (out.z > 0) sum += f.reflectance * smith_g1(d, out, m);
      }
    }
  return sum / (double(n) * n);
}

V3f direction_at_cos(float mu) {
  mu = std::max(mu, 1e-6f);
  return V3f(std::sqrt(1 - mu * mu), 0, mu);
}

float transmittance(const RoughPlasticBsdf& b, float cos_theta) {
  const std::vector<float>& t = *b.external_transmittance;
  float x = cos_theta * (kTableSize - 1);
  int i = std::min(int(x), kTableSize - 2);
  float a = x - float(i);
  return t[i] * (1 - a) + t[i + 1] * a;
}

struct LobeProbability {
  float specular, diffuse;
};

LobeProbability lobes(const RoughPlasticBsdf& b, float cos_wo) {
  float t = transmittance(b, cos_wo);
  float p_s = (1 - t) * b.specular_sampling_weight, p_d = t * (1 - b.specular_sampling_weight);
  float sum = p_s + p_d;
  if (!(sum > 0)) return {0, 1};
  return {p_s / sum, p_d / sum};
}

}  // namespace

void prepare(RoughPlasticBsdf& b) {
  auto table = std::make_shared<std::vector<float>>(kTableSize);
  double internal = 0;
  for (int i = 0; i < kTableSize; ++i) {
    float mu = float(i) / (kTableSize - 1);
    V3f w = direction_at_cos(mu);
    (*table)[i] = float(rough_interface_albedo(b.distribution, w, b.eta, true, 64));
    // Mitsuba's estimate of the hemispherical internal reflectance: 2 mean(R(mu) mu) over the
    // same 64 cosines (the coat seen from inside has eta < 1: total internal reflection).
    internal += rough_interface_albedo(b.distribution, w, 1 / b.eta, false, 64) * w.z;
  }
  b.external_transmittance = std::move(table);
  b.internal_reflectance = float(2 * internal / kTableSize);
  float d = mean_of(b.diffuse), s = mean_of(b.specular);
  b.specular_sampling_weight = d + s > 0 ? s / (d + s) : 0.5f;
}

Color eval(const RoughPlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const Microfacet& d = b.distribution;
  const V3f h = normalize(wo + wi);
  const float f = fresnel_dielectric(dot(wo, h), b.eta).reflectance;
  const float g = smith_g1(d, wo, h) * smith_g1(d, wi, h);
  Color value = eval_texture(b.specular, uv) * (f * microfacet_d(d, h) * g / (4 * wo.z * wi.z));
  Color rho = eval_texture(b.diffuse, uv);
  Color internal = b.nonlinear ? rho * b.internal_reflectance : Color(b.internal_reflectance);
  value += rho / (Color(1) - internal) *
           (kInvPi / (b.eta * b.eta) * transmittance(b, wo.z) * transmittance(b, wi.z));
  return value;
}

float pdf(const RoughPlasticBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords&) {
  const LobeProbability p = lobes(b, wo.z);
  const V3f h = normalize(wo + wi);
  const float wi_h = dot(wi, h);
  float specular = wi_h > 0 ? visible_normal_pdf(b.distribution, wo, h) / (4 * wi_h) : 0;
  return p.specular * specular + p.diffuse * cosine_hemisphere_pdf(wi.z);
}

std::optional<BsdfSample> sample(const RoughPlasticBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  const LobeProbability p = lobes(b, wo.z);
  V3f wi = u_lobe < p.specular ? reflect(wo, sample_visible_normal(b.distribution, wo, u))
                               : sample_cosine_hemisphere(u);
  if (wi.z <= 0) return std::nullopt;
  float density = pdf(b, wo, wi, uv);
  if (!(density > 0)) return std::nullopt;
  return BsdfSample{wi, eval(b, wo, wi, uv) * (wi.z / density), density, false};
}

}  // namespace darkroom
