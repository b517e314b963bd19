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
}

float Distribution1D::sample(float u, float* pdf, std::size_t* cell) const {
  const std::size_t n = size();
  // The cell i with cdf_[i] <= u < cdf_[i + 1]; empty cells (equal bounds) are never chosen.
  auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
  std::size_t i = std::min<std::size_t>(std::size_t(it - cdf_.begin()) - 1, n - 1);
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
