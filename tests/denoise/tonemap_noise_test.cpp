// What a viewer sees of the noise: a wall lit over 8 stops (left to right) at 16 samples, raw and
// denoised, through `tonemap --op drago` and `reinhard-local` (each with its paper's defaults).
// The figure is noise_gain.h's, taken against the truth through the same operator: the rms of
// ln(Y(x) / Y(truth)) over the pixels whose truth maps into [1e-3, 0.99], denoised over raw. The
// local operator adapts to its input, so its figure includes what the noise does to the
// adaptation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "renderer/denoise/denoise.h"
#include "tests/denoise/denoise_fixtures.h"
#include "tonemap/drago.h"
#include "tonemap/radiance_series.h"
#include "tonemap/reinhard_local.h"

namespace darkroom::denoise {
namespace {

using darkroom::testing::Surface;
using darkroom::testing::SyntheticRender;

constexpr int kWidth = 128, kHeight = 48;

// rms ln(Y_x / Y_truth) (channel G: the wall is grey) over the visible, unclipped pixels.
double display_noise(const Image& x, const Image& truth) {
  double sum = 0;
  int n = 0;
  for (int y = 0; y < truth.height; ++y)
    for (int i = 0; i < truth.width; ++i) {
      const double t = truth.at(i, y, 1), v = x.at(i, y, 1);
      if (t < 1e-3 || t > 0.99 || v <= 0) continue;
      sum += std::pow(std::log(v / t), 2);
      ++n;
    }
  EXPECT_GT(n, kWidth * kHeight / 2);
  return std::sqrt(sum / n);
}

struct Gains {
  double drago = 0, reinhard_local = 0;
};

Gains measure() {
  // 2^-5 .. 2^3 times an albedo of 0.6, smooth in x.
  auto ramp = [](double x, double) {
    const float light = float(std::exp2(-5.0 + 8.0 * x / kWidth));
    return Surface{{0.6f * light, 0.6f * light, 0.6f * light}, {0.6f, 0.6f, 0.6f}, {0, 0, 1}};
  };
  SyntheticRender render{ramp, kWidth, kHeight};
  const std::vector<MergePart> parts = render.parts(16, 4);
  const Image raw = rgb_channels(merge_parts(parts, {}).image);
  const DenoiseInput input = prepare_denoise_input(parts, InputOptions{}, [](const std::string&) {});
  const DenoiseParams params;
  const Image denoised = denoise(input, params).image;
  const Image truth = render.truth();
  auto gain = [&](const std::function<ToneMapped(const Image&)>& op) {
    const Image t = op(truth).image;
    return display_noise(op(denoised).image, t) / display_noise(op(raw).image, t);
  };
  Gains g;
  g.drago = gain([](const Image& i) { return drago(i); });
  g.reinhard_local = gain([](const Image& i) { return reinhard_local(i); });
  std::printf("[ measured ] display noise denoised / raw: drago %.3f, reinhard-local %.3f\n",
              g.drago, g.reinhard_local);
  return g;
}

TEST(DenoiseTonemap, NoiseAfterDragoAndReinhardLocalIsPinned) {
  const Gains g = measure();
  // Measured: drago 0.096, reinhard-local 0.091 (16 samples in 4 parts; raw: 0.25 relative
  // noise per pixel). Bounds either side: a denoiser that stopped denoising the ramp, or one
  // that flattened it (its error then no longer shrinks with the noise), leaves them.
  EXPECT_LT(g.drago, 0.13);
  EXPECT_GT(g.drago, 0.05);
  EXPECT_LT(g.reinhard_local, 0.13);
  EXPECT_GT(g.reinhard_local, 0.05);
}

}  // namespace
}  // namespace darkroom::denoise
