// The report's radiance experiment as a check, shared by the synthetic, photograph and render
// tests: an operator must map k·image to the same 8-bit sRGB picture as image, within one code
// (a float rounding at a code boundary), for every operator and both its fast and exact paths.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/tonemap/test_images.h"
#include "tonemap/display_encoding.h"
#include "tonemap/tone_operators.h"

namespace darkroom::testing {

// The radiance factors of the checks: the report's ×10 … ×1000, and a dimmer image.
inline const std::vector<float> kRadianceFactors = {10.0f, 100.0f, 1000.0f, 0.001f};

// One operator on one path, as the CLI would run it with --op and (or without) --exact.
struct OperatorPath {
  ToneOperator op;
  bool exact;
  bool automatic = false;  // reinhard --auto
  std::string name() const {
    return std::string(to_string(op)) + (automatic ? " --auto" : "") + (exact ? " --exact" : "");
  }
};

// Every operator with its fast and exact paths (reinhard has one path, with and without --auto).
inline std::vector<OperatorPath> every_operator_path() {
  std::vector<OperatorPath> paths = {{ToneOperator::reinhard, false}, {ToneOperator::reinhard, false, true}};
  for (ToneOperator op : {ToneOperator::reinhard_local, ToneOperator::durand, ToneOperator::drago})
    for (bool exact : {false, true}) paths.push_back({op, exact});
  return paths;
}

inline OperatorSettings settings_for(const OperatorPath& path, double delta = kLogAverageDelta) {
  OperatorSettings s;
  s.reinhard.auto_estimate = path.automatic;
  s.reinhard.delta = s.reinhard_local.delta = s.drago.delta = delta;
  s.reinhard_local.exact = s.durand.exact = s.drago.exact = path.exact;
  return s;
}

// 8-bit sRGB codes of the operator's display-linear output for `image` (plain RGB, bad pixels
// already fixed).
inline std::vector<std::uint8_t> srgb_codes_of(const Image& image, const OperatorPath& path,
                                               double delta = kLogAverageDelta) {
  Image out = image;
  apply_operator(path.op, out, settings_for(path, delta));
  encode_display(out, {});
  std::vector<std::uint8_t> codes(out.pixels.size());
  for (std::size_t i = 0; i < codes.size(); ++i) codes[i] = quantize_8bit(out.pixels[i]);
  return codes;
}

inline int largest_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  int worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(int(a[i]) - int(b[i])));
  return worst;
}

// What scaling the input by each of kRadianceFactors does to the operator's output.
struct ScaleChange {
  int spread = 0;               // codes between the darkest and brightest sample of the base output
  std::vector<int> per_factor;  // the largest 8-bit change, one per factor
  int worst() const { return *std::max_element(per_factor.begin(), per_factor.end()); }
};
inline ScaleChange scale_change(const Image& image, const OperatorPath& path,
                                double delta = kLogAverageDelta) {
  const std::vector<std::uint8_t> base = srgb_codes_of(image, path, delta);
  const auto [lo, hi] = std::minmax_element(base.begin(), base.end());
  ScaleChange change{*hi - *lo, {}};
  for (float factor : kRadianceFactors)
    change.per_factor.push_back(largest_difference(base, srgb_codes_of(scaled(image, factor), path, delta)));
  return change;
}

// Every factor changes no sample by more than one code. The base output must span at least
// `min_spread` codes: on a picture mapped to near-constant grey the check would prove nothing.
inline void expect_scale_invariant(const Image& image, const OperatorPath& path, int min_spread) {
  const ScaleChange change = scale_change(image, path);
  EXPECT_GE(change.spread, min_spread) << path.name() << ": the output does not use the range";
  for (std::size_t f = 0; f < kRadianceFactors.size(); ++f)
    EXPECT_LE(change.per_factor[f], 1) << path.name() << " x" << kRadianceFactors[f];
}

}  // namespace darkroom::testing
