// Random numbers that depend only on (seed, pixel, sample index), never on the thread that draws
// them (STYLE habit 8): a sample's generator is seeded from a hash of the three, so any partial
// render over any sample range and any thread count reproduces the same sample values.
#pragma once

#include <cstdint>

namespace darkroom {

// splitmix64's finaliser (Steele, Lea and Flood 2014, "Fast Splittable Pseudorandom Number
// Generators"): a bijective 64-bit mix with full avalanche.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient Statistically Good
// Algorithms for Random Number Generation"), XSH-RR output on a 64-bit LCG.
class Rng {
 public:
  Rng() = default;  // a stream to be assigned before use (renderer/sampler.h's unused fallback)
  // The stream of sample `sample` of pixel `pixel` under `seed`.
  Rng(std::uint32_t seed, std::uint64_t pixel, std::uint64_t sample) {
    std::uint64_t key = mix64(mix64(mix64(seed) ^ pixel) ^ sample);
    state_ = 0;
    inc_ = (mix64(key ^ 0x9e3779b97f4a7c15ull) << 1) | 1u;
    next_u32();
    state_ += key;
    next_u32();
  }
  std::uint32_t next_u32() {
    std::uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    std::uint32_t xorshifted = std::uint32_t(((old >> 18u) ^ old) >> 27u);
    std::uint32_t rot = std::uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((32u - rot) & 31u));
  }
  // Uniform in [0, 1): 24 random bits, so the result is exactly representable and never 1.
  float next_float() { return float(next_u32() >> 8) * (1.0f / 16777216.0f); }

 private:
  std::uint64_t state_ = 0, inc_ = 1;
};

}  // namespace darkroom
