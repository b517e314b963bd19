#include "renderer/spherical_triangle.h"

#include <algorithm>
#include <cmath>

namespace darkroom {

namespace {

constexpr float kMinSolidAngle = 1e-6f;

}  // namespace

bool prefer_solid_angle(const V3f& p0, const V3f& p1, const V3f& p2, const V3f& ref) {
  const V3f e0 = p1 - p0, e1 = p2 - p0, e2 = p2 - p1;
  const double longest2 = std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
  const V3f n = cross(e0, e1);
  const double n2 = dot(n, n);
  if (!(n2 > 0)) return false;
  const double plane_distance = dot(n, p0 - ref);  // times |n|; in double: longest2 n2 is a
  return longest2 * n2 > plane_distance * plane_distance;  // length^6

}

float longest_edge2(const V3f& p0, const V3f& p1, const V3f& p2) {
  const V3f e0 = p1 - p0, e1 = p2 - p0, e2 = p2 - p1;
  return std::max({dot(e0, e0), dot(e1, e1), dot(e2, e2)});
}

std::optional<SphericalTriangle> spherical_triangle(const V3f& p0, const V3f& p1, const V3f& p2,
                                                    const V3f& ref) {
  SphericalTriangle t;
  const V3f d0 = p0 - ref, d1 = p1 - ref, d2 = p2 - ref;
  t.a = d0 / std::sqrt(dot(d0, d0));
  t.b = d1 / std::sqrt(dot(d1, d1));
  t.c = d2 / std::sqrt(dot(d2, d2));
  // Van Oosterom and Strackee 1983: tan(omega / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a),
  // accurate for small triangles where alpha + beta + gamma - pi cancels.
  const float triple = std::fabs(dot(t.a, cross(t.b, t.c)));
  const float ab = dot(t.a, t.b), ac = dot(t.a, t.c);
  const float denominator = 1 + ab + dot(t.b, t.c) + ac;
  t.solid_angle = 2 * std::atan2(triple, denominator);
  if (!(t.solid_angle > kMinSolidAngle) || !std::isfinite(t.solid_angle)) return std::nullopt;
  // The angle at a, between the great circles a-b and a-c: between the parts of b and c
  // orthogonal to a, whose cross product is a times the triple product (subtracting multiples
  // of a from b and c leaves a . (b x c) as it is), so sin(alpha) needs no second cross product.
  const V3f b_across = t.b - t.a * ab, c_across = t.c - t.a * ac;
  const float b_length = std::sqrt(dot(b_across, b_across));
  const float c_length = std::sqrt(dot(c_across, c_across));
  if (!(b_length > 0) || !(c_length > 0)) return std::nullopt;
  t.to_c = c_across / c_length;
  const float inverse = 1 / (b_length * c_length);
  t.cos_alpha = std::clamp(dot(b_across, c_across) * inverse, -1.0f, 1.0f);
  t.sin_alpha = std::min(triple * inverse, 1.0f);
  if (!(t.sin_alpha > 0) || !(t.cos_alpha < 1)) return std::nullopt;
  return t;
}

V3f sample_spherical_triangle(const SphericalTriangle& t, const V2f& u) {
  // The sub-triangle a-b-c' of area u.x * omega: its vertex c' on the arc a-c (Arvo, steps 1-6).
  const float area = u.x * t.solid_angle;
  const float sin_area = std::sin(area), cos_area = std::cos(area);
  const float cos_alpha = t.cos_alpha, sin_alpha = t.sin_alpha;
  // sin and cos of (area - alpha) by the difference formulas: no angle alpha, no acos.
  const float s = sin_area * cos_alpha - cos_area * sin_alpha;
  const float c = cos_area * cos_alpha + sin_area * sin_alpha;
  const float uu = c - cos_alpha;
  const float vv = s + sin_alpha * dot(t.a, t.b);  // sin(alpha) cos(c), c the arc a-b
  const float denominator = (vv * s + uu * c) * sin_alpha;
  const float q = denominator != 0
                      ? std::clamp(((vv * c - uu * s) * cos_alpha - vv) / denominator, -1.0f, 1.0f)
                      : 1.0f;
  const V3f c_prime =
      t.a * q + t.to_c * std::sqrt(std::max(0.0f, 1 - q * q));
  // A point on the arc b-c' with cos(theta) to b uniform between 1 and b.c' (steps 7-8).
  const float z = 1 - u.y * (1 - dot(c_prime, t.b));
  const V3f along = c_prime - t.b * dot(c_prime, t.b);
  const float along_length = along.length();
  if (!(along_length > 0)) return t.b;
  return normalize(t.b * z + along * (std::sqrt(std::max(0.0f, 1 - z * z)) / along_length));
}

}  // namespace darkroom
