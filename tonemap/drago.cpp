// Drago et al. 2003, adaptive logarithmic mapping. See drago.h.
#include "tonemap/drago.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/parallel.h"
#include "tonemap/fast_math.h"

namespace darkroom {

Attributes drago(const Image& image, const DragoParams& params, Image& out) {
  require_colour_image(image, "drago");
  if (!(params.bias > 0 && params.bias <= 1)) fail("drago: --bias must be in (0, 1] (got {})", params.bias);
  if (!(params.ld_max > 0 && std::isfinite(params.ld_max))) fail("drago: --ldmax must be > 0 (got {})", params.ld_max);
  if (!(params.exposure > 0 && std::isfinite(params.exposure)))
    fail("drago: --exposure must be > 0 (got {})", params.exposure);

  // Lw is recomputed in each pass rather than stored: cheaper than faulting in a plane.
  const LuminanceStats stats = luminance_stats(image, params.weights, params.delta);
  const double l_wa = stats.log_average;  // world adaptation luminance: the log-average
  const double l_max_world = std::max(stats.max, 0.0);

  // Normalised luminances x = exposure · Lw / Lwa; x_max likewise from Lwmax.
  const double k = l_wa > 0 ? params.exposure / l_wa : 0.0;
  const double x_max = k * l_max_world;
  // Eq. 4: Ld = c1 · ln(x + 1) / ln(2 + 8 (x / x_max)^(ln b / ln 0.5)), c1 = Ld_max·0.01 / log10(x_max + 1).
  // As the ratio Ld/Lw = c1 · k · [ln(1 + x)/x] / ln(2 + 8 (x/x_max)^e): no 0/0 for black pixels.
  // An all-black image (x_max = 0) has no scale at all: it stays black.
  const bool defined = x_max > 0 && std::isfinite(x_max);
  const double c1 = defined ? params.ld_max * 0.01 / std::log10(x_max + 1.0) : 0.0;
  const float ck = defined ? float(c1 * k) : 0.0f, kf = float(k), inv_x_max = defined ? float(1.0 / x_max) : 0.0f;
  const float e = float(std::log(params.bias) / std::log(0.5));
  prepare_output(image, out);
  // THE SCHEDULE: the ratio of a block of luminances in three loops, not one: a single loop
  // holds more live vectors than AVX2 has registers and spills (measured 4.1 against 3.3 ns per
  // pixel on one thread of our VMs). The block form of scale_colour_by_luminance (operator.h).
  scale_colour_by_luminance(image, params.weights, out, [=](float* values, int n) __attribute__((always_inline)) {
    float numerator[kRatioBlock], biased[kRatioBlock];
    for (int i = 0; i < n; ++i) {
      // ln(1 + x)/x without cancellation for small x: with u = 1 + x rounded, ln(u)/(u − 1) is
      // exact to rounding (Goldberg's log1p trick), and tends to 1 as x → 0. log2 over log2: the
      // ln 2 factors of ln(u) and of the denominator's ln cancel, and for u = 1, ln(u)/(u − 1) → 1
      // is log2(u)/(u − 1) → 1/ln 2.
      const float u = 1.0f + kf * values[i];
      const float log2_u = fast::log2(u);
      numerator[i] = u - 1.0f > 0 ? log2_u : 1.44269504f;
    }
    for (int i = 0; i < n; ++i) {
      // (x / x_max)^e as 2^(e log2(x / x_max)); x / x_max in (0, 1] for every pixel that counts.
      const float q = kf * values[i] * inv_x_max;
      const float q_safe = q > 0 ? q : 1.0f;
      biased[i] = fast::exp2(e * fast::log2(q_safe));
    }
    for (int i = 0; i < n; ++i) {
      const float lw = values[i];
      const float u1 = (1.0f + kf * lw) - 1.0f;
      const float u1_safe = u1 > 0 ? u1 : 1.0f;
      const float ratio = ck * numerator[i] / (u1_safe * fast::log2(2.0f + 8.0f * biased[i]));
      values[i] = lw > 0 ? ratio : 0.0f;
    }
  });

  Attributes used;
  used["drago:lumWeights"] = format_luminance_weights(params.weights);
  used["drago:bias"] = params.bias;
  used["drago:Ldmax"] = params.ld_max;
  used["drago:exposure"] = params.exposure;
  used["drago:logAverage"] = l_wa;
  used["drago:Lwmax"] = l_max_world;
  used["drago:delta"] = params.delta;
  return used;
}

ToneMapped drago(const Image& image, const DragoParams& params) {
  ToneMapped result;
  result.parameters = drago(image, params, result.image);
  return result;
}

}  // namespace darkroom
