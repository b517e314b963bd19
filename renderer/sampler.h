// The numbers a path sample draws: one call of next_float() per dimension (the camera's pixel
// position first, then whatever the integrator asks for, in its order). Two kinds:
//
// - Independent: renderer/rng.h's PCG32 stream of (seed, pixel, sample), as before.
// - Sobol: Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling",
//   JCGT 9(4)), the sample index j of a pixel choosing point j of that pixel's sequence.
//
// Design of the Sobol sampler, and why:
// - Point j's value is a pure function of (seed, pixel, j, request): a part holding samples
//   [K, K+N) of a pixel takes points K..K+N-1, so merged parts are the full render, and threads
//   or pass sizes change nothing (STYLE habit 8).
// - Each request of the integrator is its own stratified set, Burley's "padded" construction
//   (his section 4; pbrt-v4's ZSobol sampler and Cycles' PMJ02 work alike): a 2-D request
//   (the pixel position) takes Sobol dimensions 0 and 1, a (0,2)-sequence, so any aligned 2^m
//   block of a pixel's samples is a (0, m, 2)-net in it; a choice with its point (which light
//   and where on it, which lobe and which direction) adds dimension 2 for the choice, so the
//   samples that chose alike still have stratified points (Sobol's first three dimensions form
//   a (1, 3)-sequence: half of a (1, m, 3)-net is a (1, m - 1, 2)-net in dimensions 0-1;
//   separate requests gave each of two lights a random half of the points, and torrey's box
//   under its background 3.3x the RMSE at 1024 spp); a 1-D request (roulette) takes dimension 0,
//   stratified in every 2^m block. Consecutive dimensions of one high-dimensional sequence were
//   measured worse:
//   Joe and Kuo's pairs (3,4), (6,7), ... form (2, 4, 2)-nets at 16 samples (16 light points
//   stratified over 4 cells only) and past 32 dimensions (five bounces) nothing was stratified;
//   against that design, measured over 4-8 seeds: the spheres under a map -3% RMSE at 16 and 64
//   spp, the Cornell box at depth 8 -6% at 16 spp, +2% at 64 (noise), -4% at 256.
// - Requests are decorrelated by shuffling the sample index per request (Burley's nested
//   uniform shuffle: an Owen scramble of the index bits, which maps every aligned block of 2^m
//   indices onto another such block, so the blocks stay nets) and each dimension is
//   Owen-scrambled by its own hash seed (Burley's section 3: a Laine-Karras style permutation on
//   reversed bits). A scramble flips each bit as a function of the bits above it only, so it
//   keeps every net property; it makes each point uniform in [0,1)^2 (so the estimate is
//   unbiased) and decorrelates pixels.
// - No dimension limit: paths of any depth are stratified at every bounce. For sample indices
//   at or beyond 2^32 (the matrices' 32 bits) the sampler falls back to the independent stream
//   of the same (seed, pixel, sample): still unbiased, just not stratified.
// - A data-dependent number of requests per bounce (no light sample on a mirror, roulette from
//   the scene's rr_depth on) shifts later requests between samples; each point stays uniform, so
//   the estimate stays unbiased and only the stratification of those later requests is lost.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "renderer/math.h"
#include "renderer/rng.h"

namespace darkroom {

enum class SamplerKind {
  Sobol,        // Owen-scrambled Sobol points per pixel (the default)
  Independent,  // independent uniform numbers (PCG32) per (seed, pixel, sample)
};

inline constexpr SamplerKind kDefaultSampler = SamplerKind::Sobol;
inline constexpr int kSobolDimensions = 3;  // of one request: a choice and a 2-D point at most

const char* sampler_name(SamplerKind kind);  // "sobol", "independent"
std::optional<SamplerKind> parse_sampler_name(const std::string& name);

// The unscrambled Sobol point `index` in dimension `dimension` (0: van der Corput, 1: its
// companion of the (0,2)-sequence, 2: the third, for a choice made with a 2-D point), as a
// 32-bit fixed-point fraction.
std::uint32_t sobol_point(int dimension, std::uint32_t index);
// A nested uniform (Owen) scramble in base 2 of a 32-bit fraction, approximated by a hash:
// bit k of the result is bit k of x flipped by a function of the seed and the bits above k.
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);
// owen_scramble(sobol_point(dimension, index), seed), computed on reversed bits (the sampler's
// fast path; tests hold it against the two-step form).
std::uint32_t scrambled_sobol(int dimension, std::uint32_t index, std::uint32_t seed);
// Burley's nested uniform shuffle of a sample index: the index owen_scrambled as a fraction,
// a permutation of the 32-bit indices that maps each aligned block of 2^m onto another.
std::uint32_t shuffle_index(std::uint32_t index, std::uint32_t seed);

class Sampler {
 public:
  // The numbers of sample `sample` of pixel `pixel` under `seed`.
  Sampler(SamplerKind kind, std::uint32_t seed, std::uint64_t pixel, std::uint64_t sample);
  // Uniform in [0, 1), 24 bits: a 1-D request.
  float next_float() {
    if (!sobol_) return fallback_.next_float();
    std::uint32_t x;
    next_sobol(&x, 1);
    return to_float(x);
  }
  // Uniform in [0, 1)^2: a 2-D request (the independent sampler: two consecutive numbers).
  V2f next_2d() {
    if (!sobol_) {
      float x = fallback_.next_float();
      return V2f(x, fallback_.next_float());
    }
    std::uint32_t p[2];
    next_sobol(p, 2);
    return V2f(to_float(p[0]), to_float(p[1]));
  }
  // A choice among discrete options (which light, which lobe) and the 2-D point that then
  // places the sample, as one request: the point is dimensions 0-1, the choice dimension 2 of
  // the same Sobol point, so the points of the samples that made one choice stay stratified
  // (two independent requests gave each light of two a random half of the points).
  struct ChoiceAndPoint {
    float choice;
    V2f point;
  };
  ChoiceAndPoint next_choice_and_point() {
    if (!sobol_) {
      // The order the integrator drew them in before this request existed (the point's y
      // first, as GCC evaluated V2f(next_float(), next_float())), so that independent renders
      // stay bit for bit what they were.
      const float choice = fallback_.next_float();
      const float y = fallback_.next_float();
      return {choice, V2f(fallback_.next_float(), y)};
    }
    std::uint32_t p[3];
    next_sobol(p, 3);
    return {to_float(p[2]), V2f(to_float(p[0]), to_float(p[1]))};
  }
  int requests_made() const { return request_; }

 private:
  static float to_float(std::uint32_t x) { return float(x >> 8) * (1.0f / 16777216.0f); }
  std::uint64_t request_key();
  void next_sobol(std::uint32_t* point, int dimensions);
  Rng fallback_;  // the independent stream; seeded only for the independent sampler
  std::uint64_t pixel_key_ = 0;
  std::uint32_t reversed_index_ = 0;  // the sample index bit-reversed, as the shuffle takes it
  int request_ = 0;
  bool sobol_ = false;
};

}  // namespace darkroom
