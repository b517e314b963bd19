// Piecewise-constant distributions for importance sampling tabulated functions (an environment
// map's luminance): a 1-D one by inverting its CDF, and a 2-D one on [0, 1)^2 as a marginal
// over rows times a conditional over the columns of the chosen row (pbrt-v3 section 13.6.7).
// Densities are with respect to area on [0, 1) (or length on [0, 1) in 1-D).
//
// The inversion finds its cell through a guide table (Chen and Asau 1974, "On generating random
// variates from an empirical distribution", AIIE Transactions 6(2)): for each of G equal slices
// of u, the first cell its lowest u falls in, so that a sample searches only the cells between
// two neighbouring entries instead of the whole CDF. It is still the inversion of the CDF (the
// same cell as the binary search, sample_by_search, which the tests hold it to), so it keeps
// the sampler's stratification, which an alias table's O(1) lookup would scramble.
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

class Distribution1D {
 public:
  Distribution1D() = default;
  // n >= 1 non-negative values, one per cell of width 1/n. All zero: integral() == 0, and
  // sampling falls back to uniform (a caller with integral 0 should not sample at all).
  explicit Distribution1D(const std::vector<float>& values);

  std::size_t size() const { return cdf_.size() - 1; }
  // Mean of the values: the integral of the step function over [0, 1).
  double integral() const { return integral_; }
  // x in [0, 1) with density pdf(x); *cell = the cell holding x.
  float sample(float u, float* pdf, std::size_t* cell = nullptr) const;
  // The same by a binary search of the whole CDF: the reference for the guide table.
  float sample_by_search(float u, float* pdf, std::size_t* cell = nullptr) const;
  float pdf(float x) const;
  // Probability of cell i (its value / sum).
  float cell_probability(std::size_t i) const;

 private:
  // Size n + 1, cdf_[0] = 0, cdf_[n] = 1; the values themselves are not kept (8 bytes a cell: a
  // 4096 x 2048 env map's distribution takes 64 MiB).
  std::vector<double> cdf_;
  // guide_[k], k = 0 .. G: the first index j with cdf_[j] > k / G (n for k = G), G a power of two
  // near n / 4 (a byte a cell beside the CDF's eight).
  std::vector<std::uint32_t> guide_;
  double integral_ = 0;
  float finish(float u, std::size_t i, float* pdf, std::size_t* cell) const;
};

class Distribution2D {
 public:
  Distribution2D() = default;
  // values: rows of `columns` values each, row-major (values[row * columns + column]); row r
  // covers y in [r / rows, (r + 1) / rows).
  Distribution2D(const std::vector<float>& values, std::size_t columns, std::size_t rows);

  double integral() const { return marginal_.integral(); }
  std::size_t columns() const { return columns_; }
  std::size_t rows() const { return rows_; }
  // A point of [0, 1)^2 (x = column direction) with density *pdf; pdf == 0 when integral() == 0.
  V2f sample(const V2f& u, float* pdf) const;
  float pdf(const V2f& p) const;

 private:
  std::size_t columns_ = 0, rows_ = 0;
  std::vector<Distribution1D> conditional_;  // one per row
  Distribution1D marginal_;                  // over rows, from the rows' integrals
};

}  // namespace darkroom
