// Exact Fresnel reflectance of unpolarised light: at a dielectric interface (real relative IOR,
// with refraction and total internal reflection) and at a conductor (complex IOR eta + i k).
// Conventions as in Mitsuba 3 (fresnel.h): eta = IOR of the inside (below the surface, z < 0)
// over that of the outside; cos_i is signed, negative when the direction comes from inside.
#pragma once

#include "renderer/math.h"

namespace darkroom {

struct DielectricFresnel {
  float reflectance = 1;  // F, the fraction reflected (1 under total internal reflection)
  float cos_t = 0;        // cosine of the refracted direction, of opposite sign to cos_i
  float eta_it = 1;       // IOR of the transmitted side over the incident side
  float eta_ti = 1;       // its inverse
};

// Fresnel's equations for a dielectric (Born and Wolf, "Principles of Optics", sec. 1.5.2,
// eq. 21a/b; unpolarised = the mean of the s and p reflectances). eta == 1 reflects nothing.
DielectricFresnel fresnel_dielectric(float cos_i, float eta);

// Conductor with complex relative IOR eta + i k, |cos_i| <= 1 and cos_i >= 0 (Moeller 1988,
// "Optics", the closed form of |r_s|^2 and |r_p|^2 through a^2 + b^2). eta = 0, k = 1 gives 1
// (an ideal mirror), as Mitsuba 3's conductor with material "none".
float fresnel_conductor(float cos_i, float eta, float k);
Color fresnel_conductor(float cos_i, const Color& eta, const Color& k);

// The hemispherical mean of F(cos) weighted by the cosine, 2 int_0^1 F(mu) mu dmu, integrated
// numerically (Mitsuba uses fits by Egan and Hilgeman 1973 / d'Eon and Irving 2011 instead; the
// exact value keeps plastic's energy balance exact: (1 - Fdr(1/eta)) eta^2 = 1 - Fdr(eta)).
double fresnel_diffuse_reflectance(double eta);

// Refraction of w (pointing away from the surface) through the microfacet normal m, given the
// cosine of the refracted direction and eta_ti from fresnel_dielectric(dot(w, m), eta).
inline V3f refract(const V3f& w, const V3f& m, float cos_t, float eta_ti) {
  return m * (dot(w, m) * eta_ti + cos_t) - w * eta_ti;
}

}  // namespace darkroom
