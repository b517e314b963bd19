// Mitsuba's `spot` emitter: a point source at the origin of its frame shining down +z with
// intensity I (W sr^-1) inside cutoff_angle, at full strength within beam_width and falling off
// linearly in angle between the two (Mitsuba 3, src/emitters/spot.cpp, falloff_curve); an
// optional texture is projected over the cone (uv = 1/2 + 1/2 (x, y) / (z tan cutoff)).
#pragma once

#include <cmath>
#include <optional>

#include "renderer/math.h"
#include "renderer/texture.h"

namespace darkroom {

struct SpotLight {
  V3f position{0, 0, 0};
  M44f to_local;          // world -> light frame (rotation part used)
  Color intensity{1};     // at the centre of the beam
  float cutoff_angle = 20 * kPi / 180;  // radians (Mitsuba's default 20 degrees)
  float beam_width = 15 * kPi / 180;    // radians (Mitsuba's default: 3/4 of the cutoff)
  std::optional<Texture> texture;
};

// Fraction of the intensity sent along `local` (unit, the light's frame): 1 within the beam,
// linear in the angle down to 0 at the cutoff, 0 beyond.
inline float spot_falloff(const SpotLight& spot, const V3f& local) {
  float cos_theta = local.z;
  if (!(cos_theta > std::cos(spot.cutoff_angle))) return 0;
  if (cos_theta >= std::cos(spot.beam_width)) return 1;
  float theta = std::acos(std::clamp(cos_theta, -1.0f, 1.0f));
  return std::clamp((spot.cutoff_angle - theta) / (spot.cutoff_angle - spot.beam_width), 0.0f, 1.0f);
}

// Power over the cone: I 2 pi [1 + (sin b - sin c) / (c - b)] for beam b < cutoff c (the
// falloff integrated over the sphere), I 2 pi (1 - cos c) when b == c.
inline float spot_falloff_solid_angle(const SpotLight& spot) {
  float b = spot.beam_width, c = spot.cutoff_angle;
  if (c - b < 1e-6f) return 2 * kPi * (1 - std::cos(c));
  return 2 * kPi * (1 + (std::sin(b) - std::sin(c)) / (c - b));
}

}  // namespace darkroom
