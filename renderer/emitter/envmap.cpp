#include "renderer/emitter/envmap.h"

#include <cassert>
#include <cmath>

namespace darkroom {

namespace {

constexpr float kOneMinusEpsilon = 0.99999994f;

float wrap01(float x) {
  x -= std::floor(x);
  return x < 1 ? x : 0;  // -tiny - floor(-tiny) rounds to 1
}

// Bilinear radiance at (u, v), Mitsuba's texel placement (see the header).
Color lookup(const EnvironmentMap& map, const V2f& uv) {
  const int w = map.width, h = map.height;
  float px = wrap01(uv.x - 0.5f / float(w)) * float(w);
  int x0 = std::min(int(px), w - 1);
  float fx = px - float(x0);
  int x1 = x0 + 1 == w ? 0 : x0 + 1;
  float py = map.centred_rows ? std::clamp(uv.y * float(h) - 0.5f, 0.0f, float(h - 1))
                              : std::clamp(uv.y, 0.0f, 1.0f) * float(h - 1);
  int y0 = std::min(int(py), h - 2);
  float fy = py - float(y0);
  auto texel = [&](int x, int y) { return map.texels[std::size_t(y) * w + x]; };
  return (texel(x0, y0) * (1 - fx) + texel(x1, y0) * fx) * (1 - fy) +
         (texel(x0, y0 + 1) * (1 - fx) + texel(x1, y0 + 1) * fx) * fy;
}

}  // namespace

V2f envmap_direction_to_uv(const V3f& d) {
  float u = std::atan2(d.x, -d.z) * (0.5f * kInvPi);
  return V2f(wrap01(u), std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi);
}

V3f envmap_uv_to_direction(const V2f& uv) {
  float theta = uv.y * kPi, phi = uv.x * 2 * kPi;
  float sin_theta = std::sin(theta);
  return V3f(std::sin(phi) * sin_theta, std::cos(theta), -std::cos(phi) * sin_theta);
}

EnvironmentMap make_environment_map(int width, int height, std::vector<Color> texels, float scale,
                                    const M44f& to_world, bool centred_rows) {
  assert(width >= 2 && height >= 3 && texels.size() == std::size_t(width) * height);
  EnvironmentMap map;
  map.width = width;
  map.height = height;
  map.texels = std::move(texels);
  map.scale = scale;
  map.to_world = to_world;
  map.to_local = to_world.inverse();
  map.centred_rows = centred_rows;
  const int rows = centred_rows ? 2 * height : height - 1;
  // Luminance at the cell corners: corner (i, k) at u = (i + 1/2) / W, v = k / rows.
  std::vector<float> corner(std::size_t(width) * (rows + 1));
  for (int k = 0; k <= rows; ++k)
    for (int i = 0; i < width; ++i) {
      V2f uv((float(i) + 0.5f) / float(width), std::min(float(k) / float(rows), 1.0f));
      corner[std::size_t(k) * width + i] = std::max(0.0f, luminance(lookup(map, uv)));
    }
  std::vector<float> cells(std::size_t(width) * rows);
  for (int k = 0; k < rows; ++k) {
    double theta0 = kPi * double(k) / rows, theta1 = kPi * double(k + 1) / rows;
    // Mean of sin(theta) over the band: the solid angle its cells cover, per unit v.
    double mean_sin = (std::cos(theta0) - std::cos(theta1)) / (theta1 - theta0);
    for (int i = 0; i < width; ++i) {
      int next = i + 1 == width ? 0 : i + 1;
      double sum = double(corner[std::size_t(k) * width + i]) + corner[std::size_t(k) * width + next] +
                   corner[std::size_t(k + 1) * width + i] + corner[std::size_t(k + 1) * width + next];
      cells[std::size_t(k) * width + i] = float(0.25 * sum * mean_sin);
    }
  }
  map.distribution = Distribution2D(cells, std::size_t(width), std::size_t(rows));
  return map;
}

Color envmap_radiance(const EnvironmentMap& map, const V3f& towards_light) {
  V3f local = normalize(transform_vector(map.to_local, towards_light));
  return lookup(map, envmap_direction_to_uv(local)) * map.scale;
}

EnvmapSample sample_envmap(const EnvironmentMap& map, const V2f& u) {
  EnvmapSample s;
  float pdf_cell = 0;
  V2f p = map.distribution.sample(u, &pdf_cell);
  if (!(pdf_cell > 0)) return s;
  V2f uv(wrap01(p.x + 0.5f / float(map.width)), p.y);
  V3f local = envmap_uv_to_direction(uv);
  float sin_theta = std::sqrt(local.x * local.x + local.z * local.z);
  if (!(sin_theta > 0)) return s;
  // Jacobian of (u, v) -> direction: d omega = 2 pi^2 sin(theta) du dv.
  s.pdf = pdf_cell / (2 * kPi * kPi * sin_theta);
  s.direction = normalize(transform_vector(map.to_world, local));
  s.radiance = lookup(map, uv) * map.scale;
  return s;
}

float envmap_pdf(const EnvironmentMap& map, const V3f& towards_light) {
  V3f local = normalize(transform_vector(map.to_local, towards_light));
  float sin_theta = std::sqrt(local.x * local.x + local.z * local.z);
  if (!(sin_theta > 0)) return 0;
  V2f uv = envmap_direction_to_uv(local);
  V2f p(wrap01(uv.x - 0.5f / float(map.width)), std::min(uv.y, kOneMinusEpsilon));
  return map.distribution.pdf(p) / (2 * kPi * kPi * sin_theta);
}

double envmap_luminance_integral(const EnvironmentMap& map) {
  // The distribution's integral is the mean over cells of luminance x sin(theta), i.e. the
  // integral over (u, v) in [0, 1)^2; d omega = 2 pi^2 sin(theta) du dv.
  return 2.0 * kPi * kPi * map.distribution.integral() * map.scale;
}

}  // namespace darkroom
