#include "renderer/sampler.h"

#include <array>
#include <cassert>

namespace darkroom {

namespace {

using Matrix = std::array<std::uint32_t, 32>;  // column k: the direction number v_{k+1}

// The generator matrices of Sobol dimensions 0 to 2: the identity (van der Corput); then Joe
// and Kuo 2008's first two entries, the primitive polynomials x + 1 (m_1 = 1) and x^2 + x + 1
// (m_1 = 1, m_2 = 3), through Bratley and Fox 1988's recurrence v_k = a_1 v_{k-1} ^ ... ^
// v_{k-s} ^ (v_{k-s} / 2^s). Dimension 1 is Pascal's triangle mod 2.
constexpr std::array<Matrix, kSobolDimensions> make_matrices() {
  std::array<Matrix, kSobolDimensions> matrices{};
  for (int k = 0; k < 32; ++k) matrices[0][k] = 1u << (31 - k);
  matrices[1][0] = 1u << 31;
  for (int k = 1; k < 32; ++k) matrices[1][k] = matrices[1][k - 1] ^ (matrices[1][k - 1] >> 1);
  matrices[2][0] = 1u << 31;  // m_1 / 2
  matrices[2][1] = 3u << 30;  // m_2 / 4
  for (int k = 2; k < 32; ++k)
    matrices[2][k] = matrices[2][k - 1] ^ matrices[2][k - 2] ^ (matrices[2][k - 2] >> 2);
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

// A dimension's columns bit-reversed, as byte tables indexed by the bytes of the bit-reversed
// index: the scramble works on reversed bits, and the sampler's index shuffle yields the
// reversed shuffled index, so the fast path looks up its bytes as they are (four lookups for a
// 32-bit index, which the shuffle makes dense) and reverses once, at the end.
using ByteTables = std::array<std::array<std::uint32_t, 256>, 4>;
constexpr ByteTables reversed_byte_tables(const Matrix& columns) {
  ByteTables tables{};
  for (int byte = 0; byte < 4; ++byte)
    for (std::uint32_t value = 0; value < 256; ++value) {
      std::uint32_t x = 0;
      for (int bit = 0; bit < 8; ++bit)  // bit `bit` of this byte is index bit 31 - 8 byte - bit
        if ((value >> bit) & 1u) x ^= reverse_bits(columns[std::size_t(31 - 8 * byte - bit)]);
      tables[std::size_t(byte)][value] = x;
    }
  return tables;
}
constexpr ByteTables kReversedDimension1 = reversed_byte_tables(kMatrices[1]);
constexpr ByteTables kReversedDimension2 = reversed_byte_tables(kMatrices[2]);

// Dimension `dimension`'s point, bit-reversed, of the index whose bit reversal is given.
// Dimension 0 (van der Corput) reversed is the index itself.
std::uint32_t reversed_point(int dimension, std::uint32_t reversed_index) {
  if (dimension == 0) return reverse_bits(reversed_index);
  const ByteTables& t = dimension == 1 ? kReversedDimension1 : kReversedDimension2;
  return t[0][reversed_index & 0xffu] ^ t[1][(reversed_index >> 8) & 0xffu] ^
         t[2][(reversed_index >> 16) & 0xffu] ^ t[3][reversed_index >> 24];
}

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
  return reverse_bits(
      laine_karras_permutation(reversed_point(dimension, reverse_bits(index)), seed));
}

std::uint32_t shuffle_index(std::uint32_t index, std::uint32_t seed) {
  return owen_scramble(index, seed);
}

Sampler::Sampler(SamplerKind kind, std::uint32_t seed, std::uint64_t pixel, std::uint64_t sample) {
  if (kind != SamplerKind::Sobol || sample > 0xffffffffull) {  // independent throughout
    fallback_ = Rng(seed, pixel, sample);
    return;
  }
  // A key of its own (not the fallback stream's): shuffles and scrambles depend on (seed, pixel)
  // only, never on the sample, so that the points of one pixel form one scrambled sequence.
  pixel_key_ = mix64(mix64(std::uint64_t(seed) ^ 0x5d0b1e5a3c6f2d17ull) ^ pixel);
  reversed_index_ = reverse_bits(std::uint32_t(sample));
  sobol_ = true;
}

// 64 hash bits for the next request: the index shuffle and a dimension's scramble seed.
std::uint64_t Sampler::request_key() {
  return mix64(pixel_key_ ^ (std::uint64_t(++request_) * 0x9e3779b97f4a7c15ull));
}

// The next request's point in Sobol dimensions 0 .. dimensions - 1 of one shuffled index, each
// dimension with its own scramble seed.
void Sampler::next_sobol(std::uint32_t* point, int dimensions) {
  assert(dimensions >= 1 && dimensions <= kSobolDimensions);
  const std::uint64_t key = request_key(), more = dimensions > 1 ? mix64(key) : 0;
  const std::uint32_t seeds[kSobolDimensions] = {std::uint32_t(key >> 32), std::uint32_t(more >> 32),
                                                  std::uint32_t(more)};
  // reverse_bits(shuffle_index(index, key)): the shuffled index as the tables take it.
  const std::uint32_t reversed_shuffled =
      laine_karras_permutation(reversed_index_, std::uint32_t(key));
  for (int d = 0; d < dimensions; ++d)  // scrambled_sobol(d, shuffled index, seeds[d])
    point[d] =
        reverse_bits(laine_karras_permutation(reversed_point(d, reversed_shuffled), seeds[d]));
}

}  // namespace darkroom
