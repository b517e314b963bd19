// What Mitsuba 3's `principled` and `principledthin` share (its principledhelpers.h): Burley's
// Disney BRDF pieces (Burley 2012, "Physically-Based Shading at Disney", SIGGRAPH course notes;
// Burley 2015, "Extending the Disney BRDF to a BSDF with Integrated Subsurface Scattering") in
// Mitsuba's parameterisation: the GGX alphas of roughness and anisotropy, Schlick's Fresnel, the
// GTR1 clearcoat distribution, and the diffuse lobe with retro-reflection, flatness and sheen.
#pragma once

#include "renderer/bsdf/microfacet.h"
#include "renderer/math.h"

namespace darkroom::principled {

// (1 - cos)^5 with cos clamped to [0, 1] (Burley 2012, sec. 5.3).
float schlick_weight(float cos);

// ((eta - 1) / (eta + 1))^2, the reflectance at normal incidence.
inline float schlick_r0(float eta) {
  const float r = (eta - 1) / (eta + 1);
  return r * r;
}

// Schlick's approximation F = r0 + (1 - r0) (1 - cos)^5 as Mitsuba evaluates it (calc_schlick):
// cos_i signed (negative from inside, eta = inside over outside); leaving the denser side, the
// refracted cosine takes cos_i's place (0 beyond the critical angle).
Color schlick(const Color& r0, float cos_i, float eta);

// The base colour normalised by its luminance (1 when black): Burley 2012's tint colour.
Color tint(const Color& base_color);

// The main lobe's GGX distribution: alpha = roughness^2, stretched along the tangent by
// 1 / sqrt(1 - 0.9 anisotropic) and squeezed across by it (Burley 2012, addendum B), at least
// 0.001 (Mitsuba's calc_dist_params).
Microfacet specular_distribution(float roughness, float anisotropic);

// GTR1, Burley 2012's eq. 4 with gamma = 1: D(m) = (a^2 - 1) / (pi ln(a^2) (1 + (a^2 - 1) m.z^2)),
// normalised so that the integral of D(m) m.z is 1; the clearcoat's, with a = lerp(0.1, 0.001,
// clearcoat_gloss). gtr1_sample draws m with density D(m) m.z.
float gtr1_d(float alpha, const V3f& m);
V3f gtr1_sample(float alpha, const V2f& u);
inline float clearcoat_alpha(float gloss) { return 0.1f * (1 - gloss) + 0.001f * gloss; }

// Burley's diffuse (2012, eq. 4 without the base colour and 1/pi), with retro-reflection and,
// at `flatness`, Hanrahan-Krueger's flattened lobe (Burley 2015, sec. 3), as Mitsuba sums them:
// cos_o, cos_i the directions' |cos| to the normal, cos_d the cosine between the half vector
// and wi.
float diffuse_shape(float cos_o, float cos_i, float cos_d, float roughness, float flatness);

// Mitsuba's mac_mic_compatibility: wo sees the microfacet m (turned to wo's side) from its front,
// and wi from the side the lobe needs (the same for reflection, the other for transmission).
inline bool sees_microfacet(const V3f& m, const V3f& wo, const V3f& wi, bool reflection) {
  const V3f mo = wo.z < 0 ? -m : m;
  return dot(wo, mo) > 0 && (reflection ? dot(wi, mo) > 0 : dot(wi, mo) < 0);
}

// The sheen's colour: white, tinted towards the base colour by sheen_tint.
Color sheen_colour(const Color& base_color, float sheen_tint);

}  // namespace darkroom::principled
