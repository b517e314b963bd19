// Mitsuba's `directional` emitter: a distant source delivering irradiance E (W m^-2, on a surface
// facing it) along one direction, from outside the scene (a delta in direction: light sampling only).
#pragma once

#include "renderer/math.h"

namespace darkroom {

struct DirectionalLight {
  V3f direction{0, 0, 1};  // unit, the way the light travels (Mitsuba: to_world applied to +z)
  Color irradiance{1};
};

}  // namespace darkroom
