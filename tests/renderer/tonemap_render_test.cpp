// The report's radiance experiment on a render of ours: the Cornell box of scenes/, whose open
// front shows the black void around the box, tone-mapped at ×10 … ×1000 and ×0.001 by every
// operator on its fast and exact paths (tests/tonemap/scale_check.h; the synthetic and photograph
// cases are in tests/tonemap).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "renderer/render.h"
#include "renderer/scene/scene_parser.h"
#include "tests/tonemap/scale_check.h"

namespace darkroom {
namespace {

TEST(RenderedScaleConsistency, CornellBoxWithItsBlackBackground) {
  const Scene scene =
      load_scene(DARKROOM_SOURCE_DIR "/scenes/cornell_box.xml", {{"res", "96"}, {"spp", "16"}});
  RenderSettings settings;
  settings.seed = 1;
  const Image rendered = render_scene(scene, settings).image;  // R, G, B, then the moments
  Image rgb = Image::rgb(rendered.width, rendered.height);
  std::size_t black = 0;
  for (std::size_t i = 0; i < rgb.pixel_count(); ++i) {
    const float* p = rendered.pixels.data() + i * rendered.channels;
    std::copy_n(p, 3, rgb.pixels.data() + 3 * i);
    black += p[0] == 0 && p[1] == 0 && p[2] == 0;
  }
  const double fraction = double(black) / double(rgb.pixel_count());
  std::printf("[ measured ] Cornell box 96x96, 16 spp: %.1f%% black pixels\n", 100 * fraction);
  EXPECT_GT(fraction, 0.02) << "the render has too few black pixels to test";
  for (const testing::OperatorPath& path : testing::every_operator_path())
    testing::expect_scale_invariant(rgb, path, 100);
}

}  // namespace
}  // namespace darkroom
