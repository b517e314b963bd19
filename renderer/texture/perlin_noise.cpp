#include "renderer/texture/perlin_noise.h"

#include <array>
#include <cmath>
#include <cstdint>

#include "renderer/rng.h"

namespace darkroom {

namespace {

// 256 lattice hashes: a Fisher-Yates shuffle of 0..255 driven by splitmix64 from a fixed key,
// doubled so that p[p[x] + y] needs no wrap (Perlin's scheme, with our own fixed shuffle).
std::array<std::uint8_t, 512> make_permutation() {
  std::array<std::uint8_t, 512> p{};
  for (int i = 0; i < 256; ++i) p[i] = std::uint8_t(i);
  std::uint64_t state = 0x5eed0fdeadbeefull;
  for (int i = 255; i > 0; --i) {
    state = mix64(state + 0x9e3779b97f4a7c15ull);
    const int j = int(state % std::uint64_t(i + 1));
    std::swap(p[i], p[j]);
  }
  for (int i = 0; i < 256; ++i) p[256 + i] = p[i];
  return p;
}

const std::array<std::uint8_t, 512>& permutation() {
  static const std::array<std::uint8_t, 512> table = make_permutation();
  return table;
}

// 6t^5 - 15t^4 + 10t^3: zero first and second derivatives at 0 and 1 (Perlin 2002, sect. 2).
float fade(float t) { return t * t * t * (t * (t * 6 - 15) + 10); }
float lerp(float t, float a, float b) { return a + t * (b - a); }

// A lattice coordinate modulo 256 (the pattern repeats every 256 units, as Perlin's does),
// defined for every finite float, however large or negative.
int lattice_cell(float floor_value) {
  const float wrapped = floor_value - 256.0f * std::floor(floor_value / 256.0f);
  return int(wrapped) & 255;
}

// The dot of (x, y, z) with one of the 12 vectors to the edges of a cube, chosen by the hash's
// low 4 bits (16 entries, four repeated: Perlin 2002, sect. 3).
float gradient(int hash, float x, float y, float z) {
  const int h = hash & 15;
  const float u = h < 8 ? x : y;
  const float v = h < 4 ? y : (h == 12 || h == 14 ? x : z);
  return ((h & 1) ? -u : u) + ((h & 2) ? -v : v);
}

}  // namespace

float perlin_noise(const V3f& point) {
  if (!std::isfinite(point.x) || !std::isfinite(point.y) || !std::isfinite(point.z)) return 0;
  const auto& p = permutation();
  const float fx = std::floor(point.x), fy = std::floor(point.y), fz = std::floor(point.z);
  const int X = lattice_cell(fx), Y = lattice_cell(fy), Z = lattice_cell(fz);
  const float x = point.x - fx, y = point.y - fy, z = point.z - fz;
  const float u = fade(x), v = fade(y), w = fade(z);
  const int A = p[X] + Y, AA = p[A] + Z, AB = p[A + 1] + Z;
  const int B = p[X + 1] + Y, BA = p[B] + Z, BB = p[B + 1] + Z;
  return lerp(w,
              lerp(v, lerp(u, gradient(p[AA], x, y, z), gradient(p[BA], x - 1, y, z)),
                   lerp(u, gradient(p[AB], x, y - 1, z), gradient(p[BB], x - 1, y - 1, z))),
              lerp(v,
                   lerp(u, gradient(p[AA + 1], x, y, z - 1),
                        gradient(p[BA + 1], x - 1, y, z - 1)),
                   lerp(u, gradient(p[AB + 1], x, y - 1, z - 1),
                        gradient(p[BB + 1], x - 1, y - 1, z - 1))));
}

float turbulence(const V3f& p, int octaves) {
  float sum = 0, weight = 1;
  V3f q = p;
  for (int i = 0; i < octaves; ++i) {
    sum += weight * std::fabs(perlin_noise(q));
    weight *= 0.5f;
    q *= 2.0f;
  }
  return sum;
}

Color marble(const MarbleParameters& m, const V3f& object_point) {
  const V3f p = object_point * m.scale;
  const float t = 0.5f + 0.5f * std::sin(m.frequency * p.x + m.amplitude * turbulence(p, m.octaves));
  return m.color0 * (1 - t) + m.color1 * t;
}

}  // namespace darkroom
