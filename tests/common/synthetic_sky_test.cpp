// The procedural images Darkroom ships instead of downloaded data: the lat-long sky the scenes
// light with.
#include <gtest/gtest.h>

#include "common/synthetic_sky.h"

namespace darkroom {
namespace {

TEST(LatLongSky, ZenithAtTheTopGroundBelowTheHorizonColumnsAlike) {
  LatLongSkyParams params;
  const Image sky = make_latlong_sky(params);
  ASSERT_EQ(sky.width, 256);
  ASSERT_EQ(sky.height, 128);
  // Top row: close to the zenith colour (its centre is 0.7 degrees from the pole).
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sky.pixel(0, 0)[c], params.zenith[c], 0.02f * params.zenith[c] + 0.02f);
  // Every row below the horizon is the ground; every row above it is between horizon and zenith.
  for (int y = 0; y < sky.height; ++y) {
    const bool above = y < sky.height / 2;
    for (int c = 0; c < 3; ++c) {
      const float v = sky.pixel(0, y)[c];
      if (above) {
        EXPECT_GE(v, std::min(params.zenith[c], params.horizon[c]) - 1e-6f) << y;
        EXPECT_LE(v, std::max(params.zenith[c], params.horizon[c]) + 1e-6f) << y;
      } else {
        EXPECT_EQ(v, params.ground[c]) << y;
      }
      for (int x = 1; x < sky.width; x += 17) EXPECT_EQ(sky.pixel(x, y)[c], v);
    }
  }
  // Bluer towards the zenith: blue over red grows row by row above the horizon.
  for (int y = 1; y < sky.height / 2; ++y)
    EXPECT_GE(sky.pixel(0, y - 1)[2] / sky.pixel(0, y - 1)[0], sky.pixel(0, y)[2] / sky.pixel(0, y)[0]);
}

}  // namespace
}  // namespace darkroom
