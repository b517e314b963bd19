#include "common/synthetic_sky.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "common/parallel.h"

namespace darkroom {

namespace {

// Integer hash -> [0, 1); the value noise below needs only a stable, well-mixed lattice.
float lattice(int x, int y) {
  std::uint32_t h = std::uint32_t(x) * 0x8da6b343u ^ std::uint32_t(y) * 0xd8163841u;
  h ^= h >> 15;
  h *= 0x2c1b3c6du;
  h ^= h >> 12;
  h *= 0x297a2d39u;
  h ^= h >> 15;
  return float(h >> 8) * (1.0f / 16777216.0f);
}

// Smoothly interpolated value noise, two octaves; `cell` is in pixels.
float value_noise(float x, float y, float cell) {
  float sum = 0, weight = 1, norm = 0;
  for (int octave = 0; octave < 2; ++octave) {
    float fx = x / cell, fy = y / cell;
    int ix = int(std::floor(fx)), iy = int(std::floor(fy));
    float tx = fx - ix, ty = fy - iy;
    tx = tx * tx * (3 - 2 * tx);
    ty = ty * ty * (3 - 2 * ty);
    float top = lattice(ix, iy) * (1 - tx) + lattice(ix + 1, iy) * tx;
    float bottom = lattice(ix, iy + 1) * (1 - tx) + lattice(ix + 1, iy + 1) * tx;
    sum += weight * (top * (1 - ty) + bottom * ty);
    norm += weight;
    weight *= 0.5f;
    cell *= 0.5f;
  }
  return sum / norm;
}

}  // namespace

Image make_synthetic_sky(const SyntheticSkyParams& params) {
  Image image = Image::rgb(params.width, params.height);
  const float w = float(params.width), h = float(params.height);
  const float sun_x = 0.72f * w, sun_y = 0.25f * h, sun_r = std::max(1.5f, 0.015f * h);
  parallel_for_rows(params.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < params.width; ++x) {
        const float u = (x + 0.5f) / w, v = (y + 0.5f) / h;
        const float horizon = 0.62f + 0.04f * std::sin(10.7f * u) + 0.015f * std::sin(37.0f * u);
        float* p = image.pixel(x, y);
        if (v < horizon) {
          // Sky: brighter and whiter towards the horizon, plus the sun's glow and disk.
          const float t = v / horizon;
          const float sky = 1.0f + 7.0f * t * t;
          const float d = std::hypot(x + 0.5f - sun_x, y + 0.5f - sun_y);
          const float glow = 60.0f * std::exp(-d / (0.04f * h));
          const float disk = d < sun_r ? params.sun_radiance : 0.0f;
          p[0] = sky * (0.35f + 0.4f * t) + glow * 1.0f + disk * 1.0f;
          p[1] = sky * (0.55f + 0.3f * t) + glow * 0.8f + disk * 0.95f;
          p[2] = sky * 1.0f + glow * 0.55f + disk * 0.85f;
        } else {
          // Foreground: textured ground that falls off by ~5 stops into the near shadow.
          const float depth = (v - horizon) / (1.0f - horizon);
          const float texture = 0.4f + 1.2f * value_noise(float(x), float(y), 0.03f * h);
          const float falloff = 0.03f * std::exp(-3.5f * depth);
          p[0] = falloff * texture * 0.30f;
          p[1] = falloff * texture * 0.25f;
          p[2] = falloff * texture * 0.20f;
          // A lit window in the foreground: a small, very bright rectangle.
          if (u > 0.18f && u < 0.24f && depth > 0.35f && depth < 0.55f) {
            p[0] = params.window_radiance * 1.0f;
            p[1] = params.window_radiance * 0.85f;
            p[2] = params.window_radiance * 0.6f;
          }
        }
      }
    }
  });
  return image;
}

Image make_latlong_sky(const LatLongSkyParams& params) {
  Image image = Image::rgb(params.width, params.height);
  for (int y = 0; y < params.height; ++y) {
    // Row centre's polar angle from +y: elevation = pi/2 - theta.
    const double theta = (double(y) + 0.5) / double(params.height) * 3.14159265358979323846;
    const double sin_elevation = std::cos(theta);
    float rgb[3];
    for (int c = 0; c < 3; ++c) {
      if (sin_elevation > 0) {
        const double t = std::sqrt(sin_elevation);
        rgb[c] = float(params.horizon[c] * (1 - t) + params.zenith[c] * t);
      } else {
        rgb[c] = params.ground[c];
      }
    }
    for (int x = 0; x < params.width; ++x)
      for (int c = 0; c < 3; ++c) image.pixel(x, y)[c] = rgb[c];
  }
  return image;
}

}  // namespace darkroom
