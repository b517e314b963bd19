// Microfacet distributions shared by the rough models (roughconductor, roughdielectric,
// roughplastic): Beckmann and GGX (Trowbridge-Reitz), anisotropic with alpha_u along the
// shading frame's x, alpha_v along y; Smith's masking G1 in its exact form; normals sampled
// from the distribution of visible normals D_w(m) = G1(w, m) max(0, w.m) D(m) / w.z
// (Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", eq. 38).
#pragma once

#include "renderer/math.h"
#include "renderer/texture.h"

namespace darkroom {

enum class MicrofacetType {
  Beckmann,  // Mitsuba's default
  Ggx,
};

struct Microfacet {
  MicrofacetType type = MicrofacetType::Beckmann;
  float alpha_u = 0.1f, alpha_v = 0.1f;  // Mitsuba's default alpha = 0.1
};

// The roughness of a BSDF as the scene gives it: alpha_u and alpha_v each a constant or a
// texture (its luminance is the value, as Mitsuba's eval_1 of a colour texture).
struct Roughness {
  MicrofacetType type = MicrofacetType::Beckmann;
  Texture alpha_u{ConstantTexture{Color(0.1f)}};
  Texture alpha_v{ConstantTexture{Color(0.1f)}};
  bool anisotropic = false;  // alpha_u and alpha_v given apart: the frame's tangent matters
};

// The distribution at a surface point; alphas clamped to >= 1e-4 as Mitsuba does.
Microfacet microfacet_at(const Roughness& roughness, const TextureCoords& uv);

// D(m), normalised so that the integral of D(m) m.z over the hemisphere is 1.
// Beckmann: exp(-(x^2/au^2 + y^2/av^2)/z^2) / (pi au av z^4); GGX: Walter et al. 2007, eq. 33,
// in Heitz 2014's anisotropic form (eq. 85).
float microfacet_d(const Microfacet& d, const V3f& m);

// Smith's G1(v, m): 1 / (1 + Lambda(v)) where v sees the front of m, else 0. GGX's Lambda
// (Heitz 2014, eq. 86) is closed-form; Beckmann's exact one (eq. 80) is used where Mitsuba takes
// Walter's rational fit (< 0.35% apart), so that the visible-normal pdf is exactly the density
// of the sampler below.
float smith_g1(const Microfacet& d, const V3f& v, const V3f& m);

// A normal m drawn from D_w(m); w.z > 0 (callers flip w to the upper side). GGX: Heitz 2018,
// "Sampling the GGX Distribution of Visible Normals" (JCGT 7(4)), listing 1. Beckmann: the
// stretch / standard-slope / unstretch scheme of Heitz and d'Eon 2014, "Importance Sampling
// Microfacet-Based BSDFs using the Distribution of Visible Normals", sec. 4, with the standard
// configuration's slope CDF inverted numerically.
V3f sample_visible_normal(const Microfacet& d, const V3f& w, const V2f& u);
float visible_normal_pdf(const Microfacet& d, const V3f& w, const V3f& m);

}  // namespace darkroom
