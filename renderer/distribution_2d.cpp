#include "renderer/distribution_2d.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace darkroom {

namespace {

// The largest float below 1: samples stay inside [0, 1).
constexpr float kOneMinusEpsilon = 0.99999994f;

}  // namespace

Distribution1D::Distribution1D(const std::vector<float>& values) {
  assert(!values.empty());
  const std::size_t n = values.size();
  cdf_.assign(n + 1, 0.0);
  // Accumulated in double: a 4096-wide row of float sums would lose the small cells' share.
  // Negative and non-finite values count as 0.
  for (std::size_t i = 0; i < n; ++i) {
    float v = values[i];
    cdf_[i + 1] = cdf_[i] + (std::isfinite(v) && v > 0 ? double(v) : 0.0);
  }
  integral_ = cdf_[n] / double(n);
  for (std::size_t i = 1; i <= n; ++i)
    cdf_[i] = cdf_[n] > 0 ? cdf_[i] / cdf_[n] : double(i) / double(n);
  cdf_[n] = 1;
  std::size_t slices = 1;
  while (slices * 4 < n) slices *= 2;
  guide_.resize(slices + 1);
  // cdf_[j] * slices is exact (a power of two), so the comparison with the integer k is too.
  std::size_t j = 0;
  for (std::size_t k = 0; k < slices; ++k) {
    while (j < n && !(cdf_[j] * double(slices) > double(k))) ++j;
    guide_[k] = std::uint32_t(j);
  }
  guide_[slices] = std::uint32_t(n);
}

float Distribution1D::sample(float u, float* pdf, std::size_t* cell) const {
  const std::size_t n = size(), slices = guide_.size() - 1;
  // u's slice k (u float, slices <= 2^30: u * slices is exact in double): k / G <= u < (k + 1)
  // / G, so the first cdf_[j] > u lies in [guide_[k], guide_[k + 1]] (the CDF is
  // non-decreasing; cdf_[n] = 1 > u bounds the last slice).
  const std::size_t k = std::min(std::size_t(double(u) * double(slices)), slices - 1);
  const auto first = cdf_.begin() + guide_[k], last = cdf_.begin() + guide_[k + 1] + 1;
  auto it = std::upper_bound(first, last, double(u));
  std::size_t i = std::min<std::size_t>(std::size_t(it - cdf_.begin()) - 1, n - 1);
  return finish(u, i, pdf, cell);
}

float Distribution1D::sample_by_search(float u, float* pdf, std::size_t* cell) const {
  const std::size_t n = size();
  // The cell i with cdf_[i] <= u < cdf_[i + 1]; empty cells (equal bounds) are never chosen.
  auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
  std::size_t i = std::min<std::size_t>(std::size_t(it - cdf_.begin()) - 1, n - 1);
  return finish(u, i, pdf, cell);
}

// x inside cell i, where u falls in the cell's CDF interval, with the cell's density.
float Distribution1D::finish(float u, std::size_t i, float* pdf, std::size_t* cell) const {
  const std::size_t n = size();
  double width = cdf_[i + 1] - cdf_[i];
  double du = width > 0 ? (double(u) - cdf_[i]) / width : 0.5;
  if (pdf) *pdf = float(width * double(n));
  if (cell) *cell = i;
  return std::min(float((double(i) + du) / double(n)), kOneMinusEpsilon);
}

float Distribution1D::pdf(float x) const {
  const std::size_t n = size();
  if (!(x >= 0 && x < 1)) return 0;
  std::size_t i = std::min<std::size_t>(std::size_t(x * float(n)), n - 1);
  return float((cdf_[i + 1] - cdf_[i]) * double(n));
}

float Distribution1D::cell_probability(std::size_t i) const {
  return float(cdf_[i + 1] - cdf_[i]);
}

Distribution2D::Distribution2D(const std::vector<float>& values, std::size_t columns,
                               std::size_t rows)
    : columns_(columns), rows_(rows) {
  assert(columns > 0 && rows > 0 && values.size() == columns * rows);
  std::vector<float> row_integrals(rows);
  conditional_.reserve(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    conditional_.emplace_back(
        std::vector<float>(values.begin() + r * columns, values.begin() + (r + 1) * columns));
    row_integrals[r] = float(conditional_.back().integral());
  }
  marginal_ = Distribution1D(row_integrals);
}

V2f Distribution2D::sample(const V2f& u, float* pdf) const {
  float pdf_row = 0, pdf_column = 0;
  std::size_t row = 0;
  float y = marginal_.sample(u.y, &pdf_row, &row);
  float x = conditional_[row].sample(u.x, &pdf_column);
  *pdf = integral() > 0 ? pdf_row * pdf_column : 0;
  return V2f(x, y);
}

float Distribution2D::pdf(const V2f& p) const {
  if (!(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1) || integral() <= 0) return 0;
  std::size_t row = std::min<std::size_t>(std::size_t(p.y * float(rows_)), rows_ - 1);
  return marginal_.pdf(p.y) * conditional_[row].pdf(p.x);
}

}  // namespace darkroom
