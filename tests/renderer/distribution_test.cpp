// The piecewise-constant distributions behind env-map sampling: the pdf integrates to 1, the
// pdf returned with a sample is the one pdf() gives, empty cells are never drawn, and samples
// follow the pdf (chi-squared over the cells).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "renderer/distribution_2d.h"
#include "renderer/rng.h"

namespace darkroom::testing {
namespace {

// Values with zero cells and a dynamic range of 1e4, so a broken marginal shows.
std::vector<float> test_values(std::size_t columns, std::size_t rows) {
  Rng rng(3, 0, 0);
  std::vector<float> v(columns * rows);
  for (std::size_t i = 0; i < v.size(); ++i) {
    float x = rng.next_float();
    v[i] = x < 0.15f ? 0.0f : std::pow(10.0f, 4 * rng.next_float());
  }
  v[5] = 0;
  return v;
}

TEST(Distribution1DTest, SamplesInsideTheirCellWithItsDensity) {
  Distribution1D d({1, 0, 3, 4});
  EXPECT_DOUBLE_EQ(d.integral(), 2.0);
  Rng rng(1, 0, 0);
  for (int i = 0; i < 10000; ++i) {
    float pdf = 0;
    std::size_t cell = 0;
    float x = d.sample(rng.next_float(), &pdf, &cell);
    ASSERT_GE(x, 0.0f);
    ASSERT_LT(x, 1.0f);
    ASSERT_NE(cell, 1u);  // the empty cell
    EXPECT_EQ(std::size_t(x * 4), cell);
    EXPECT_FLOAT_EQ(pdf, d.pdf(x));
  }
  EXPECT_FLOAT_EQ(d.pdf(0.9f), 4 / 8.0f * 4);
  // All zero: uniform, integral 0.
  Distribution1D zero({0, 0});
  EXPECT_EQ(zero.integral(), 0.0);
}

// The guide table's lookup is the inversion by binary search, cell for cell and bit for bit: on
// random u, on every cell boundary of the CDF and beside it, and with runs of empty cells
// (sizes below and above the guide's slice count, a peaked row like a sun's).
TEST(Distribution1DTest, GuideTableFindsTheCellTheSearchFinds) {
  for (std::size_t n : {1u, 2u, 3u, 7u, 64u, 1000u, 4097u}) {
    std::vector<float> values = test_values(n, 1);
    if (n >= 64) {
      for (std::size_t i = 0; i < n / 2; ++i) values[i] = 0;
      values[n / 2] = 1e6f;
    }
    const Distribution1D d(values);
    std::vector<float> us;
    Rng rng(7, n, 0);
    for (int i = 0; i < 20000; ++i) us.push_back(rng.next_float());
    double boundary = 0;  // the CDF at cell i's lower edge
    for (std::size_t i = 0; i <= n; ++i) {
      const float b = float(boundary);
      if (i < n) boundary += d.cell_probability(i);
      us.push_back(std::nextafter(b, 0.0f));
      us.push_back(b);
      us.push_back(std::nextafter(b, 1.0f));
    }
    for (float u : us) {
      if (!(u >= 0 && u < 1)) continue;
      float pdf = 0, pdf_ref = 0;
      std::size_t cell = 0, cell_ref = 0;
      const float x = d.sample(u, &pdf, &cell), x_ref = d.sample_by_search(u, &pdf_ref, &cell_ref);
      ASSERT_EQ(cell, cell_ref) << "n " << n << " u " << u;
      ASSERT_EQ(x, x_ref);
      ASSERT_EQ(pdf, pdf_ref);
    }
  }
}

TEST(Distribution2DTest, PdfIntegratesToOne) {
  const std::size_t columns = 7, rows = 5;
  Distribution2D d(test_values(columns, rows), columns, rows);
  // Midpoint rule on a grid 3x finer than the cells: exact for a piecewise-constant pdf.
  const int n = 3;
  double sum = 0;
  for (std::size_t y = 0; y < rows * n; ++y)
    for (std::size_t x = 0; x < columns * n; ++x)
      sum += d.pdf(V2f((x + 0.5f) / (columns * n), (y + 0.5f) / (rows * n)));
  EXPECT_NEAR(sum / double(columns * rows * n * n), 1.0, 1e-5);
  EXPECT_EQ(d.pdf(V2f(1.0f, 0.5f)), 0.0f);
  EXPECT_EQ(d.pdf(V2f(0.5f, -0.1f)), 0.0f);
}

TEST(Distribution2DTest, SamplesFollowThePdfByChiSquared) {
  const std::size_t columns = 7, rows = 5;
  std::vector<float> values = test_values(columns, rows);
  Distribution2D d(values, columns, rows);
  double total = 0;
  for (float v : values) total += v;
  const int samples = 400000;
  std::vector<double> counts(columns * rows, 0);
  Rng rng(11, 0, 0);
  for (int i = 0; i < samples; ++i) {
    float pdf = 0;
    V2f p = d.sample(V2f(rng.next_float(), rng.next_float()), &pdf);
    ASSERT_TRUE(p.x >= 0 && p.x < 1 && p.y >= 0 && p.y < 1);
    ASSERT_NEAR(pdf, d.pdf(p), 1e-4f * pdf);
    std::size_t cx = std::size_t(p.x * columns), cy = std::size_t(p.y * rows);
    counts[cy * columns + cx] += 1;
  }
  double chi2 = 0;
  int dof = -1;
  for (std::size_t i = 0; i < values.size(); ++i) {
    double expected = samples * values[i] / total;
    if (values[i] == 0) {
      EXPECT_EQ(counts[i], 0) << "empty cell " << i << " was sampled";
      continue;
    }
    chi2 += (counts[i] - expected) * (counts[i] - expected) / expected;
    ++dof;
  }
  // Wilson-Hilferty: chi2/dof is ~normal with mean 1 - 2/(9 dof), sd sqrt(2/(9 dof)) after a
  // cube root; 5 sd is a false alarm rate of ~3e-7.
  double z = (std::cbrt(chi2 / dof) - (1 - 2.0 / (9 * dof))) / std::sqrt(2.0 / (9 * dof));
  std::printf("chi2 = %.1f on %d dof (z = %.2f)\n", chi2, dof, z);
  EXPECT_LT(z, 5.0);
}

}  // namespace
}  // namespace darkroom::testing
