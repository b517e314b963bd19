// The numbers a path sample draws: one call of next_float() per dimension (the camera's pixel
// position first, then whatever the integrator asks for, in its order). Two kinds:
//
// - Independent: renderer/rng.h's PCG32 stream of (seed, pixel, sample), as before.
// - Sobol: Owen-scrambled Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling",
//   JCGT 9(4)), the sample index j of a pixel choosing point j of that pixel's sequence.
//
// Design of the Sobol sampler, and why:
// - Point j's value in dimension d is a pure function of (seed, pixel, j, d): a part holding
//   samples [K, K+N) of a pixel takes points K..K+N-1, so merged parts are the full render, and
//   threads or pass sizes change nothing (STYLE habit 8).
// - One Sobol sequence of kSobolDimensions dimensions (Joe and Kuo 2008's direction numbers,
//   "new-joe-kuo-6.21201", chosen for good two-dimensional projections), not pbrt-v4's padded
//   2-D pairs: the integrator draws its numbers in threes (light: select + 2-D point; BSDF: lobe
//   + 2-D direction), so fixed pairs of consecutive calls would split each 2-D point across two
//   unrelated pairs. Every pair of Sobol dimensions is itself a well-stratified 2-D set, whatever
//   the grouping; dimensions 0 and 1 (the pixel position) form a (0,2)-sequence.
// - Each dimension of each pixel is Owen-scrambled by its own hash seed (Burley's section 3:
//   a Laine-Karras style permutation on reversed bits). Such a scramble flips each bit as a
//   function of the bits above it only, so it keeps every net property of the points; it makes
//   each point uniform in the unit cube (so the estimate is unbiased) and decorrelates pixels.
//   No index shuffle is needed: without padding there are no dimension groups to decorrelate.
// - Past kSobolDimensions (a path deeper than about five bounces), or for sample indices at
//   or beyond 2^32 (the matrices' 32 bits), the sampler falls back to the independent stream of
//   the same (seed, pixel, sample): still unbiased, just not stratified there.
// - A data-dependent number of calls per bounce (no light sample on a mirror, roulette from
//   depth 5) shifts later dimensions between samples; each point stays uniform, so the estimate
//   stays unbiased and only the stratification of those later dimensions is lost.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "renderer/rng.h"

namespace darkroom {

enum class SamplerKind {
  Sobol,        // Owen-scrambled Sobol points per pixel (the default)
  Independent,  // independent uniform numbers (PCG32) per (seed, pixel, sample)
};

inline constexpr SamplerKind kDefaultSampler = SamplerKind::Sobol;
inline constexpr int kSobolDimensions = 32;

const char* sampler_name(SamplerKind kind);  // "sobol", "independent"
std::optional<SamplerKind> parse_sampler_name(const std::string& name);

// The unscrambled Sobol point `index` in dimension `dimension` (< kSobolDimensions), as a
// 32-bit fixed-point fraction.
std::uint32_t sobol_point(int dimension, std::uint32_t index);
// A nested uniform (Owen) scramble in base 2 of a 32-bit fraction, approximated by a hash:
// bit k of the result is bit k of x flipped by a function of the seed and the bits above k.
std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed);
// owen_scramble(sobol_point(dimension, index), seed), computed on reversed bits (the sampler's
// fast path; tests hold it against the two-step form).
std::uint32_t scrambled_sobol(int dimension, std::uint32_t index, std::uint32_t seed);

class Sampler {
 public:
  // The numbers of sample `sample` of pixel `pixel` under `seed`.
  Sampler(SamplerKind kind, std::uint32_t seed, std::uint64_t pixel, std::uint64_t sample);
  // Uniform in [0, 1), 24 bits: the next dimension.
  float next_float() {
    if (dimension_ >= sobol_dimensions_) return fallback_.next_float();
    return float(next_sobol() >> 8) * (1.0f / 16777216.0f);
  }
  int dimensions_used() const { return dimension_; }

 private:
  std::uint32_t next_sobol();
  Rng fallback_;
  std::uint64_t pixel_key_ = 0;
  std::uint32_t index_ = 0;
  int dimension_ = 0;
  int sobol_dimensions_ = 0;  // 0 for the independent sampler
};

}  // namespace darkroom
