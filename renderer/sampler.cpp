#include "renderer/sampler.h"

#include <array>
#include <cassert>

namespace darkroom {

namespace {

// Joe and Kuo's primitive polynomials and initial direction numbers for Sobol dimensions 2..32
// (their file new-joe-kuo-6.21201, columns s, a, m_1..m_s; dimension 1 is the van der Corput
// sequence). Data, not code: the generator matrices below are built from it at compile time.
struct DirectionData {
  int degree;                      // s
  std::uint32_t polynomial;        // a: the inner coefficients of the primitive polynomial
  std::array<std::uint32_t, 7> m;  // m_1..m_s (odd, m_k < 2^k)
};
constexpr DirectionData kJoeKuo[kSobolDimensions - 1] = {
    {1, 0, {1}},
    {2, 1, {1, 3}},
    {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},
    {4, 1, {1, 1, 3, 3}},
    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}},
    {5, 4, {1, 1, 5, 5, 5}},
    {5, 7, {1, 1, 7, 11, 19}},
    {5, 11, {1, 1, 5, 1, 1}},
    {5, 13, {1, 1, 1, 3, 11}},
    {5, 14, {1, 3, 5, 5, 31}},
    {6, 1, {1, 3, 3, 9, 7, 49}},
    {6, 13, {1, 1, 1, 15, 21, 21}},
    {6, 16, {1, 3, 1, 13, 27, 49}},
    {6, 19, {1, 1, 1, 15, 7, 5}},
    {6, 22, {1, 3, 1, 15, 13, 25}},
    {6, 25, {1, 1, 5, 5, 19, 61}},
    {7, 1, {1, 3, 7, 11, 23, 15, 103}},
    {7, 4, {1, 3, 7, 13, 13, 15, 69}},
    {7, 7, {1, 1, 3, 13, 7, 35, 63}},
    {7, 8, {1, 3, 5, 9, 1, 25, 53}},
    {7, 14, {1, 3, 1, 13, 9, 35, 107}},
    {7, 19, {1, 3, 1, 5, 27, 61, 31}},
    {7, 21, {1, 1, 5, 11, 19, 41, 61}},
    {7, 28, {1, 3, 5, 3, 3, 13, 69}},
    {7, 31, {1, 1, 7, 13, 1, 19, 1}},
    {7, 32, {1, 3, 7, 5, 13, 19, 59}},
    {7, 37, {1, 1, 3, 9, 25, 29, 41}},
    {7, 41, {1, 3, 5, 13, 23, 1, 55}},
    {7, 42, {1, 3, 7, 3, 13, 59, 17}},
};

// A transcription check: every m_k is odd and below 2^k (else the columns are not a valid
// Sobol generator matrix).
constexpr bool valid_direction_data() {
  for (const DirectionData& data : kJoeKuo)
    for (int k = 0; k < data.degree; ++k)
      if (data.m[std::size_t(k)] % 2 == 0 || data.m[std::size_t(k)] >= (2u << k)) return false;
  return true;
}
static_assert(valid_direction_data());

using Matrix = std::array<std::uint32_t, 32>;  // column k: the direction number v_{k+1}

// Bratley and Fox 1988 / Joe and Kuo 2003, eq. (3): v_k = m_k / 2^k for k <= s, then the
// recurrence v_k = a_1 v_{k-1} ^ ... ^ a_{s-1} v_{k-s+1} ^ v_{k-s} ^ (v_{k-s} / 2^s).
constexpr std::array<Matrix, kSobolDimensions> make_matrices() {
  std::array<Matrix, kSobolDimensions> matrices{};
  for (int k = 0; k < 32; ++k) matrices[0][k] = 1u << (31 - k);
  for (int d = 1; d < kSobolDimensions; ++d) {
    const DirectionData& data = kJoeKuo[d - 1];
    const int s = data.degree;
    Matrix& v = matrices[d];
    for (int k = 0; k < 32; ++k) {
      if (k < s) {
        v[k] = data.m[k] << (31 - k);
        continue;
      }
      std::uint32_t x = v[k - s] ^ (v[k - s] >> s);
      for (int i = 1; i < s; ++i)
        if ((data.polynomial >> (s - 1 - i)) & 1u) x ^= v[k - i];
      v[k] = x;
    }
  }
  return matrices;
}

constexpr std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

constexpr std::array<Matrix, kSobolDimensions> kMatrices = make_matrices();

// The same columns bit-reversed: the scramble works on reversed bits, so the fast path builds
// the reversed point directly and reverses once, at the end.
constexpr std::array<Matrix, kSobolDimensions> reversed(std::array<Matrix, kSobolDimensions> m) {
  for (Matrix& columns : m)
    for (std::uint32_t& c : columns) c = reverse_bits(c);
  return m;
}
constexpr std::array<Matrix, kSobolDimensions> kReversedMatrices = reversed(kMatrices);

// Vegdahl 2021, "Building a Better LK Hash" (improving Burley 2020's eq. (4)), on reversed bits.
// A carry or a product by an even constant moves information only from low bits to high ones,
// i.e. (once reversed back) from leading digits to trailing ones: each step is a nested scramble.
std::uint32_t laine_karras_permutation(std::uint32_t x, std::uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

}  // namespace

const char* sampler_name(SamplerKind kind) {
  return kind == SamplerKind::Sobol ? "sobol" : "independent";
}

std::optional<SamplerKind> parse_sampler_name(const std::string& name) {
  if (name == "sobol") return SamplerKind::Sobol;
  if (name == "independent") return SamplerKind::Independent;
  return std::nullopt;
}

std::uint32_t sobol_point(int dimension, std::uint32_t index) {
  assert(dimension >= 0 && dimension < kSobolDimensions);
  const Matrix& v = kMatrices[std::size_t(dimension)];
  std::uint32_t x = 0;
  for (int k = 0; index != 0; index >>= 1, ++k)
    if (index & 1u) x ^= v[std::size_t(k)];
  return x;
}

std::uint32_t owen_scramble(std::uint32_t x, std::uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

std::uint32_t scrambled_sobol(int dimension, std::uint32_t index, std::uint32_t seed) {
  assert(dimension >= 0 && dimension < kSobolDimensions);
  const Matrix& v = kReversedMatrices[std::size_t(dimension)];
  std::uint32_t x = 0;
  for (; index != 0; index &= index - 1) x ^= v[std::size_t(__builtin_ctz(index))];  // set bits
  return reverse_bits(laine_karras_permutation(x, seed));
}

Sampler::Sampler(SamplerKind kind, std::uint32_t seed, std::uint64_t pixel, std::uint64_t sample)
    : fallback_(seed, pixel, sample) {
  if (kind != SamplerKind::Sobol || sample > 0xffffffffull) return;  // independent throughout
  // A key of its own (not the fallback stream's): scrambles depend on (seed, pixel) only, never
  // on the sample, so that the points of one pixel form one scrambled sequence.
  pixel_key_ = mix64(mix64(std::uint64_t(seed) ^ 0x5d0b1e5a3c6f2d17ull) ^ pixel);
  index_ = std::uint32_t(sample);
  sobol_dimensions_ = kSobolDimensions;
}

std::uint32_t Sampler::next_sobol() {
  const int d = dimension_++;
  const auto scramble_seed =
      std::uint32_t(mix64(pixel_key_ ^ (std::uint64_t(d + 1) * 0x9e3779b97f4a7c15ull)));
  return scrambled_sobol(d, index_, scramble_seed);
}

}  // namespace darkroom
