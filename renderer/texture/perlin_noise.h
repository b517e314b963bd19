// Perlin's improved noise (Perlin 2002, "Improving Noise") and the turbulence and marble veins
// built from it (Perlin 1985, "An Image Synthesizer", sect. 5). Deterministic: the permutation
// is a fixed shuffle, so every run, thread and machine gets the same values.
#pragma once

#include "renderer/math.h"

namespace darkroom {

// Gradient noise at p: 0 at every integer lattice point, C2-continuous (the quintic fade),
// |noise| <= 2 (each corner term is a dot of a gradient with two +-1 components and an offset
// inside the unit cube, and the value is a convex blend of the eight). Not finite p: 0.
float perlin_noise(const V3f& p);

// sum over octaves i < n of |noise(2^i p)| / 2^i (Perlin 1985's turbulence), in [0, 4 (1 - 2^-n)].
float turbulence(const V3f& p, int octaves);

// The marble texture's parameters: a Darkroom extension (Mitsuba has no solid textures).
struct MarbleParameters {
  float scale = 1;       // p is multiplied by this before anything else (object space)
  int octaves = 8;       // of the turbulence
  float frequency = 4;   // of the veins along x, radians per unit
  float amplitude = 6;   // how far turbulence bends the veins, radians
  Color color0{0.9f, 0.88f, 0.85f};  // where the vein function is 0
  Color color1{0.25f, 0.25f, 0.3f};  // where it is 1
};

// Veins sin(frequency x + amplitude turbulence(p)) mapped from [-1, 1] to [0, 1] and between
// the two colours; p in object space, already scaled by the caller or by `scale` here.
Color marble(const MarbleParameters& marble, const V3f& p);

}  // namespace darkroom
