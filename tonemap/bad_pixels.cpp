// The bad-pixel policy. See bad_pixels.h.
#include "tonemap/bad_pixels.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "common/error.h"
#include "common/parallel.h"
#include "common/simd.h"

namespace darkroom {

BadPixelPolicy parse_bad_pixel_policy(std::string_view text) {
  if (text == "clamp") return BadPixelPolicy::clamp;
  if (text == "zero") return BadPixelPolicy::zero;
  if (text == "keep-negative") return BadPixelPolicy::keep_negative;
  fail("--bad-pixels: '{}' is not one of clamp, zero, keep-negative", text);
}

std::string_view to_string(BadPixelPolicy policy) {
  switch (policy) {
    case BadPixelPolicy::clamp: return "clamp";
    case BadPixelPolicy::zero: return "zero";
    case BadPixelPolicy::keep_negative: return "keep-negative";
  }
  return "?";
}

namespace {

constexpr int kMaxChannels = 16;

struct Survey {
  BadPixelCounts counts;
  // Largest finite sample per channel (−inf when the channel has none).
  std::array<float, kMaxChannels> max_finite;
  Survey() { max_finite.fill(-std::numeric_limits<float>::infinity()); }
};

Survey combine(const Survey& a, const Survey& b) {
  Survey r;
  for (int c = 0; c < kMaxChannels; ++c) r.max_finite[c] = std::max(a.max_finite[c], b.max_finite[c]);
  return r;
}

// Counts of rows [y0, y1), from the samples' bits: one branch-free loop of 32-bit mask sums that
// vectorises (common/simd.h). A row of W·C samples counts to at most 2^32 − 1.
DARKROOM_PIXEL_KERNEL BadPixelCounts count_rows(const Image& image, int y0, int y1) {
  BadPixelCounts counts;
  const std::size_t row = std::size_t(image.width) * std::size_t(image.channels);
  for (int y = y0; y < y1; ++y) {
    const float* p = image.pixels.data() + std::size_t(y) * row;
    std::uint32_t nan = 0, pos_inf = 0, neg_inf = 0, negative = 0;
    for (std::size_t i = 0; i < row; ++i) {
      const std::uint32_t bits = std::bit_cast<std::uint32_t>(p[i]);
      const std::uint32_t magnitude = bits & 0x7fffffffu, sign = bits >> 31;
      const std::uint32_t is_nan = magnitude > 0x7f800000u, is_inf = magnitude == 0x7f800000u;
      const std::uint32_t finite = magnitude < 0x7f800000u;
      nan += is_nan;
      pos_inf += is_inf & (sign ^ 1u);
      neg_inf += is_inf & sign;
      negative += finite & sign & std::uint32_t(magnitude != 0);  // -0 is not negative
    }
    counts.nan += nan;
    counts.positive_infinite += pos_inf;
    counts.negative_infinite += neg_inf;
    counts.negative += negative;
  }
  return counts;
}

BadPixelCounts add(const BadPixelCounts& a, const BadPixelCounts& b) {
  BadPixelCounts r;
  r.nan = a.nan + b.nan;
  r.positive_infinite = a.positive_infinite + b.positive_infinite;
  r.negative_infinite = a.negative_infinite + b.negative_infinite;
  r.negative = a.negative + b.negative;
  return r;
}

// Counts, and — only when some sample is +Inf, which is rare — each channel's largest finite
// sample, in a second (scalar) pass.
Survey survey(const Image& image) {
  if (image.channels > kMaxChannels) fail("bad pixels: {} channels, at most {} supported", image.channels, kMaxChannels);
  Survey result;
  result.counts = parallel_reduce_rows(
      image.height, BadPixelCounts{}, [&](int y0, int y1) { return count_rows(image, y0, y1); }, add);
  if (result.counts.positive_infinite == 0) return result;
  const int width = image.width, channels = image.channels;
  const Survey maxima = parallel_reduce_rows(
      image.height, Survey{},
      [&](int y0, int y1) {
        Survey s;
        for (int y = y0; y < y1; ++y) {
          const float* p = image.pixels.data() + std::size_t(y) * width * channels;
          for (int x = 0; x < width; ++x) {
            for (int c = 0; c < channels; ++c, ++p) {
              if (std::isfinite(*p)) s.max_finite[c] = std::max(s.max_finite[c], *p);
            }
          }
        }
        return s;
      },
      combine);
  result.max_finite = maxima.max_finite;
  return result;
}

}  // namespace

BadPixelCounts count_bad_pixels(const Image& image) { return survey(image).counts; }

BadPixelCounts fix_bad_pixels(Image& image, BadPixelPolicy policy) {
  const Survey s = survey(image);
  BadPixelCounts counts = s.counts;
  const bool fix_negative = policy != BadPixelPolicy::keep_negative;
  counts.changed = counts.nan + counts.positive_infinite + counts.negative_infinite + (fix_negative ? counts.negative : 0);
  if (counts.changed == 0) return counts;

  // What +Inf becomes in each channel.
  std::array<float, kMaxChannels> pos_inf_value{};
  for (int c = 0; c < image.channels; ++c) {
    float v = s.max_finite[c];
    if (!std::isfinite(v) || policy == BadPixelPolicy::zero) v = 0;
    if (fix_negative) v = std::max(v, 0.0f);  // the channel max itself may be negative
    pos_inf_value[c] = v;
  }
  const int width = image.width, channels = image.channels;
  parallel_for_rows(image.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      float* p = image.pixels.data() + std::size_t(y) * width * channels;
      for (int x = 0; x < width; ++x) {
        for (int c = 0; c < channels; ++c, ++p) {
          const float v = *p;
          if (std::isnan(v)) {
            *p = 0;
          } else if (std::isinf(v)) {
            *p = v > 0 ? pos_inf_value[c] : 0.0f;
          } else if (v < 0 && fix_negative) {
            *p = 0;
          }
        }
      }
    }
  });
  return counts;
}

std::string bad_pixel_warning(const BadPixelCounts& counts, BadPixelPolicy policy) {
  if (counts.total() == 0) return "";
  return fmt::format("{} NaN, {} +Inf, {} -Inf, {} negative samples; bad-pixel policy {}: {} replaced", counts.nan,
                     counts.positive_infinite, counts.negative_infinite, counts.negative, to_string(policy),
                     counts.changed);
}

}  // namespace darkroom
