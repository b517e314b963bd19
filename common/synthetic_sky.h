// A procedural HDR test scene that Darkroom makes itself, so the demo and the benchmarks need no
// downloaded data: a sky with a sun disk over a dark, textured foreground with a lit window.
// Its luminance spans more than 25 stops (sun ~2e5, deepest foreground ~1e-3..1e-4).
#pragma once

#include "common/image.h"

namespace darkroom {

struct SyntheticSkyParams {
  int width = 1024, height = 768;
  float sun_radiance = 2.0e5f;  // sun disk, relative to a sky of ~1..8
  float window_radiance = 50.0f;
};

// RGB float image; the same parameters always give the same pixels.
Image make_synthetic_sky(const SyntheticSkyParams& params = {});

// A clear sky as an environment map for `render` (the scenes' envmap): latitude-longitude, the
// top row the zenith (+y up, as Mitsuba's envmap), the bottom row the nadir, every column alike
// (the sun is the scenes' separate directional light). Above the horizon the colour runs from a
// pale horizon to a deeper blue zenith by sqrt(sin(elevation)); below it a constant ground.
struct LatLongSkyParams {
  int width = 256, height = 128;
  float zenith[3] = {0.25f, 0.45f, 1.0f};  // linear RGB radiance
  float horizon[3] = {1.0f, 1.05f, 1.15f};
  float ground[3] = {0.2f, 0.18f, 0.15f};
};
Image make_latlong_sky(const LatLongSkyParams& params = {});

}  // namespace darkroom
