// Sampling a triangle light by the solid angle it subtends (Arvo 1995, "Stratified Sampling of
// Spherical Triangles", SIGGRAPH): uniform over the spherical triangle that the triangle projects
// to on the unit sphere around the reference point, so its density is 1 / solid angle and the
// 1 / d^2 and cosine of area sampling disappear from the estimate. Area sampling's density in
// solid angle, d^2 / (A cos theta_light), varies most where the triangle is large against its
// distance: there (longest edge longer than the distance to the triangle's plane, Cycles 3.4's
// rule in its triangle_light_sample) the light uses this; elsewhere area sampling, which is
// cheaper. Error of one render at 128^2, MIS, Sobol, 16/64/256 spp, against area
// sampling alone (docs/performance.md, error per sample): torrey's Cornell box (a 330 x 305 lamp
// 0.5 under the ceiling) -4/-4/-3% in direct light, -9/-9/-10% at depth 8; the Cornell box -0.1%;
// the bathroom, whose window panel is seen through the window's opening, +3% (16, 64 spp).
#pragma once

#include <optional>

#include "renderer/math.h"

namespace darkroom {

struct SphericalTriangle {
  V3f a, b, c;     // unit directions to the vertices
  float solid_angle = 0;
  // The spherical angle alpha at a, by its cosine and sine (the sampler needs no more), and the
  // unit tangent at a of the arc a-c.
  float cos_alpha = 1, sin_alpha = 0;
  V3f to_c{0, 0, 0};
};

// Whether a triangle light is sampled by solid angle from `ref` (the rule above).
bool prefer_solid_angle(const V3f& p0, const V3f& p1, const V3f& p2, const V3f& ref);
// The same rule from what a light keeps per triangle: its longest edge squared, and ref's
// distance to the triangle's plane (unit normal . (p0 - ref)); one product per sample.
inline bool prefer_solid_angle(float longest_edge2, float plane_distance) {
  return longest_edge2 > plane_distance * plane_distance;
}
// The squared longest edge of (p0, p1, p2).
float longest_edge2(const V3f& p0, const V3f& p1, const V3f& p2);

// The spherical triangle of (p0, p1, p2) seen from ref; none when it is too thin to sample in
// float (solid angle below 1e-6 sr, or ref in the triangle's plane): area sampling then.
std::optional<SphericalTriangle> spherical_triangle(const V3f& p0, const V3f& p1, const V3f& p2,
                                                    const V3f& ref);

// A direction uniform in the spherical triangle for u uniform in [0, 1)^2 (Arvo's eqs. in his
// figure 2: u.x picks the sub-triangle of area u.x times the solid angle, u.y a point on its arc).
V3f sample_spherical_triangle(const SphericalTriangle& t, const V2f& u);

}  // namespace darkroom
