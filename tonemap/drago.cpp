// Drago et al. 2003, adaptive logarithmic mapping. See drago.h.
#include "tonemap/drago.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/error.h"
#include "common/parallel.h"
#include "tonemap/fast_math.h"

namespace darkroom {
namespace {

// Eq. 4 as the ratio Ld/Lw of a luminance, with the image's constants folded in.
struct RatioConstants {
  float ck;         // c1 · k, c1 = Ld_max·0.01 / log10(x_max + 1)
  float k;          // exposure / Lwa: x = k · Lw
  float inv_x_max;  // 1 / x_max
  float e;          // ln b / ln 0.5
};

// The direct evaluation on n <= kRatioBlock luminances, in place (the exact path, and the
// table's nodes). Eq. 4: Ld = c1 · ln(x + 1) / ln(2 + 8 (x / x_max)^e), taken as the ratio
// Ld/Lw = c1 · k · [ln(1 + x)/x] / ln(2 + 8 (x/x_max)^e): no 0/0 for black pixels.
// THE SCHEDULE: three loops, not one: a single loop holds more live vectors than AVX2 has
// registers and spills (measured 4.1 against 3.3 ns per pixel on one thread of our VMs).
[[gnu::always_inline]] inline void direct_ratio(const RatioConstants& c, float* values, int n) {
  float numerator[kRatioBlock], biased[kRatioBlock];
  for (int i = 0; i < n; ++i) {
    // ln(1 + x)/x without cancellation for small x: with u = 1 + x rounded, ln(u)/(u − 1) is
    // exact to rounding (Goldberg's log1p trick), and tends to 1 as x → 0. log2 over log2: the
    // ln 2 factors of ln(u) and of the denominator's ln cancel, and for u = 1, ln(u)/(u − 1) → 1
    // is log2(u)/(u − 1) → 1/ln 2.
    const float u = 1.0f + c.k * values[i];
    const float log2_u = fast::log2(u);
    numerator[i] = u - 1.0f > 0 ? log2_u : 1.44269504f;
  }
  for (int i = 0; i < n; ++i) {
    // (x / x_max)^e as 2^(e log2(x / x_max)); x / x_max in (0, 1] for every pixel that counts.
    const float q = c.k * values[i] * c.inv_x_max;
    const float q_safe = q > 0 ? q : 1.0f;
    biased[i] = fast::exp2(c.e * fast::log2(q_safe));
  }
  for (int i = 0; i < n; ++i) {
    const float lw = values[i];
    const float u1 = (1.0f + c.k * lw) - 1.0f;
    const float u1_safe = u1 > 0 ? u1 : 1.0f;
    const float ratio = c.ck * numerator[i] / (u1_safe * fast::log2(2.0f + 8.0f * biased[i]));
    values[i] = lw > 0 ? ratio : 0.0f;
  }
}

// The fast path: Ld/Lw is a smooth function of Lw alone, so it is tabulated once per image and
// interpolated. Nodes are spaced 2^-kNodeBits apart in relative terms (1024 per octave: the
// float's exponent and top 10 mantissa bits), from the image's smallest positive luminance to
// its largest; a luminance's bits give its segment and position in it directly, and within a
// segment (never straddling a power of two) Lw is linear in the bits, so the interpolation is
// linear in Lw. Error of linear interpolation: (h²/8)·|r''| with h = 2^-10 relative, about 1e-7
// of the ratio for eq. 4 (its log-log slopes are below 1); tested against the direct path.
constexpr int kNodeBits = 10;
constexpr int kNodeShift = 23 - kNodeBits;                 // bits below a node's
constexpr std::int32_t kNodeMask = (1 << kNodeShift) - 1;
constexpr std::size_t kMaxNodes = std::size_t(1) << 17;    // 128 stops; beyond, the direct path

struct RatioTable {
  std::int32_t first_bits = 0;  // float bits of node 0 (a multiple of 2^kNodeShift)
  std::int32_t last_offset = 0; // largest bits − first_bits looked up (clamp)
  std::vector<float> value, slope;  // r at node j; r(node j+1) − r(node j)
};

// Empty when the image's range does not suit the table (denormal luminances, or more than
// kMaxNodes nodes): the caller then evaluates directly.
RatioTable ratio_table(const RatioConstants& c, double min_positive, double max) {
  RatioTable t;
  const float lo = float(min_positive), hi = float(max);
  if (!(lo >= std::numeric_limits<float>::min() && hi >= lo && std::isfinite(hi))) return t;
  t.first_bits = std::bit_cast<std::int32_t>(lo) & ~kNodeMask;
  t.last_offset = std::bit_cast<std::int32_t>(hi) - t.first_bits;
  const std::size_t segments = std::size_t(t.last_offset >> kNodeShift) + 1;
  if (segments + 1 > kMaxNodes) return t;
  std::vector<float> nodes(segments + 1);
  for (std::size_t j = 0; j < nodes.size(); ++j)
    nodes[j] = std::bit_cast<float>(t.first_bits + std::int32_t(j << kNodeShift));
  for (std::size_t j = 0; j < nodes.size(); j += kRatioBlock)
    direct_ratio(c, nodes.data() + j, int(std::min<std::size_t>(kRatioBlock, nodes.size() - j)));
  t.value.assign(nodes.begin(), nodes.end() - 1);
  t.slope.resize(segments);
  for (std::size_t j = 0; j < segments; ++j) t.slope[j] = nodes[j + 1] - nodes[j];
  return t;
}

// The table lookup on n luminances, in place. Out-of-range bits (negative, NaN, +Inf: the
// bad-pixel policy removes them before, but the operator must not read past the table) are
// clamped to the table's ends; non-positive luminances give 0 as in the direct path.
[[gnu::always_inline]] inline void table_ratio(const RatioTable& t, float* __restrict values, int n) {
  const float* __restrict value = t.value.data();
  const float* __restrict slope = t.slope.data();
  const std::int32_t first = t.first_bits, last = t.last_offset;
  constexpr float kInvSegment = 1.0f / float(1 << kNodeShift);
  for (int i = 0; i < n; ++i) {
    const float lw = values[i];
    const std::int32_t offset = std::min(std::max(__builtin_bit_cast(std::int32_t, lw) - first, 0), last);
    const std::int32_t j = offset >> kNodeShift;
    const float f = float(offset & kNodeMask) * kInvSegment;
    const float ratio = value[j] + f * slope[j];
    values[i] = lw > 0 ? ratio : 0.0f;
  }
}

}  // namespace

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
  // Eq. 4's c1 = Ld_max·0.01 / log10(x_max + 1), with log10(x + 1) as log1p(x)/ln 10: for a very
  // dark image (Lwa = δ dominates, x_max ~ 1e-30) x_max + 1 rounds to 1 and log10 gives 0.
  // An all-black image (x_max = 0) has no scale at all: it stays black; so does one whose c1·k
  // overflows a float (every luminance below ~2^-128).
  const double c1 = x_max > 0 ? params.ld_max * 0.01 * std::log(10.0) / std::log1p(x_max) : 0.0;
  const bool defined = x_max > 0 && std::isfinite(x_max) && c1 * k < std::numeric_limits<float>::max();
  const RatioConstants constants{defined ? float(c1 * k) : 0.0f, float(k),
                                 defined ? float(1.0 / x_max) : 0.0f,
                                 float(std::log(params.bias) / std::log(0.5))};
  prepare_output(image, out);
  const RatioTable table = params.exact || !defined ? RatioTable{}
                                                    : ratio_table(constants, stats.min_positive, l_max_world);
  const bool tabulated = !table.value.empty();
  if (tabulated) {
    scale_colour_by_luminance(image, params.weights, out, [&](float* values, int n) __attribute__((always_inline)) {
      table_ratio(table, values, n);
    });
  } else {
    scale_colour_by_luminance(image, params.weights, out, [&](float* values, int n) __attribute__((always_inline)) {
      direct_ratio(constants, values, n);
    });
  }

  Attributes used;
  used["drago:lumWeights"] = format_luminance_weights(params.weights);
  used["drago:bias"] = params.bias;
  used["drago:Ldmax"] = params.ld_max;
  used["drago:exposure"] = params.exposure;
  used["drago:logAverage"] = l_wa;
  used["drago:Lwmax"] = l_max_world;
  used["drago:delta"] = params.delta;
  used["drago:evaluation"] = std::string(tabulated ? "table" : "direct");
  return used;
}

ToneMapped drago(const Image& image, const DragoParams& params) {
  ToneMapped result;
  result.parameters = drago(image, params, result.image);
  return result;
}

}  // namespace darkroom
