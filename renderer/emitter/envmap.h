// Mitsuba's `envmap` emitter: an infinitely distant sphere of radiance read from a
// latitude-longitude image, importance sampled in proportion to luminance times sin(theta).
//
// Mapping (Mitsuba 3, src/emitters/envmap.cpp, checked by tests/renderer/envmap_test.cpp): in the
// emitter's local frame +y is up; a local direction d has
//   u = atan2(d.x, -d.z) / (2 pi)  (wrapped to [0, 1)),   v = acos(d.y) / pi,
// so u = 0 looks down -z, u = 1/4 down +x, u = 1/2 down +z, u = 3/4 down -x, v = 0 is +y.
// Texel (i, j) of a W x H image (row 0 the top one) sits at u = (i + 1/2) / W and, in Mitsuba 3,
// v = j / (H - 1): columns are cell centres (periodic), rows run from the pole +y to the pole -y
// inclusive. Mitsuba 0.6 (src/emitters/envmap.cpp there: the same directions, a MIP-map lookup)
// put rows at cell centres too, v = (j + 1/2) / H, held constant beyond the first and last.
// Between texels the radiance is bilinear. World directions go through to_world's rotation.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/distribution_2d.h"
#include "renderer/math.h"

namespace darkroom {

struct EnvironmentMap {
  int width = 0, height = 0;      // >= 2 x 3 (Mitsuba's minimum)
  std::vector<Color> texels;      // linear RGB, row 0 = the top row (v = 0, +y)
  float scale = 1;                // Mitsuba's `scale`
  M44f to_world, to_local;        // rotations only (Imath row vectors)
  bool centred_rows = false;      // Mitsuba 0.6's vertical texel placement
  // Cells between texel sample points, so that the radiance is bilinear over each: column i
  // spans u in [(i + 1/2) / W, (i + 3/2) / W); rows are H - 1 equal bands of v (Mitsuba 3) or 2H
  // (0.6: half-texel bands). Each cell is weighted by the mean luminance at its four corners (the
  // bilinear patch's integral) times the mean of sin(theta) over its band.
  Distribution2D distribution;
};

// Builds the map from linear texels; the distribution is built here too.
EnvironmentMap make_environment_map(int width, int height, std::vector<Color> texels, float scale,
                                    const M44f& to_world, bool centred_rows = false);

// The latitude-longitude coordinates of a local direction (unit), and back.
V2f envmap_direction_to_uv(const V3f& local);
V3f envmap_uv_to_direction(const V2f& uv);

// Radiance arriving from world direction `towards_light` (the direction from the scene to the map).
Color envmap_radiance(const EnvironmentMap& map, const V3f& towards_light);

struct EnvmapSample {
  V3f direction;  // world, towards the map
  Color radiance{0};
  float pdf = 0;  // solid angle
};
EnvmapSample sample_envmap(const EnvironmentMap& map, const V2f& u);
// Solid-angle density with which sample_envmap produces world direction `towards_light`.
float envmap_pdf(const EnvironmentMap& map, const V3f& towards_light);
// Integral of the luminance over the sphere (W m^-2 sr^-1 sr): the power estimate's factor.
double envmap_luminance_integral(const EnvironmentMap& map);

}  // namespace darkroom
