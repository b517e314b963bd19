// The Gaussian blur: the direct path against a plain 2-D double sum written here, the fast paths
// (deriche, decimated) against the direct path with the tolerances stated in gaussian_blur.h, the
// border rule, awkward sizes, and GaussianBlurSet against single blurs.
#include "tonemap/gaussian_blur.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "common/error.h"

namespace darkroom {
namespace {

// out(x, y) = Σ_inside g g in / Σ_inside g g, the whole image as support (no truncation).
std::vector<double> reference_blur(const std::vector<float>& in, int w, int h, double sigma) {
  std::vector<double> out(in.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double num = 0, den = 0;
      for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
          const double g =
              std::exp(-(double(x - i) * (x - i) + double(y - j) * (y - j)) / (2 * sigma * sigma));
          num += g * in[std::size_t(j) * w + i];
          den += g;
        }
      out[std::size_t(y) * w + x] = num / den;
    }
  return out;
}

// Smooth and positive: contrast at most 4:1 anywhere.
std::vector<float> smooth_plane(int w, int h) {
  std::vector<float> p(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      p[std::size_t(y) * w + x] = float(2.5 + 1.0 * std::sin(0.07 * x + 0.4) * std::cos(0.05 * y) +
                                        0.5 * std::sin(0.31 * x));
  return p;
}

// A vertical 1:1000 step edge in the middle.
std::vector<float> step_plane(int w, int h) {
  std::vector<float> p(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) p[std::size_t(y) * w + x] = x < w / 2 ? 1.0f : 1000.0f;
  return p;
}

double max_relative_error(const std::vector<float>& got, const std::vector<float>& want) {
  double worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i)
    worst = std::max(worst, std::abs(double(got[i]) - want[i]) / std::abs(double(want[i])));
  return worst;
}

// The σ of the Reinhard local operator's nine Gaussians (α/√2 · 1.6^k, α = 1/(2√2)).
std::vector<double> reinhard_sigmas() {
  std::vector<double> s;
  for (int k = 0; k <= 8; ++k) s.push_back(0.25 * std::pow(1.6, k));
  return s;
}

const GaussianBlurSettings kExact{GaussianMethod::direct};
const GaussianBlurSettings kDeriche{GaussianMethod::deriche};
const GaussianBlurSettings kDecimated{GaussianMethod::decimated};  // the default
const GaussianBlurSettings kAllMethods[] = {kExact, kDeriche, kDecimated};
const GaussianBlurSettings kFastMethods[] = {kDeriche, kDecimated};

// Sizes for the decimated path's geometry: even and odd, one row or column, and smaller than
// the decimation itself (a 1×1 image blurred at 1/8 resolution).
const std::pair<int, int> kAwkwardSizes[] = {{97, 60}, {64, 63}, {17, 90}, {1, 70}, {70, 1},
                                             {33, 1},  {5, 7},   {2, 3},   {1, 1}};

// σ from the decimated method's first threshold (2 · min_coarse_sigma) to past the 1/8 plane's.
std::vector<double> decimated_sigmas() {
  std::vector<double> s;
  for (double sigma = 2.5; sigma < 60; sigma *= 1.17) s.push_back(sigma);
  return s;
}

// A 1:1000 step across x (vertical edge) or y, at `at`, bright on the low side or the high one.
std::vector<float> step_plane(int w, int h, bool across_x, int at, bool bright_low) {
  std::vector<float> p(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      p[std::size_t(y) * w + x] = ((across_x ? x : y) < at) == bright_low ? 1000.0f : 1.0f;
  return p;
}

TEST(GaussianBlur, DirectMatchesTwoDimensionalSumWithRenormalisedBorder) {
  const int w = 23, h = 17;
  std::vector<float> in = smooth_plane(w, h);
  in[5 * w + 3] = 40.0f;  // a spike near a corner exercises the border rule
  for (double sigma : {0.25, 0.8, 2.0, 4.5}) {
    const std::vector<float> got = gaussian_blur(in, w, h, sigma, kExact);
    const std::vector<double> want = reference_blur(in, w, h, sigma);
    for (std::size_t i = 0; i < want.size(); ++i)
      ASSERT_NEAR(got[i], want[i], 2e-6 * want[i]) << "sigma " << sigma << " pixel " << i;
  }
}

TEST(GaussianBlur, DecimatedMatchesTwoDimensionalSumNearBorders) {
  // The decimated path's own border rule (its chain renormalised over the image) against the
  // plain 2-D sum, with a spike near a corner; 23 × 17 is odd both ways and 1/8 of it is 3 × 3.
  const int w = 23, h = 17;
  std::vector<float> in = smooth_plane(w, h);
  in[5 * w + 3] = 40.0f;
  for (double sigma : {2.62, 4.5, 6.71, 10.74, 30.0}) {
    const std::vector<float> got = gaussian_blur(in, w, h, sigma, kDecimated);
    const std::vector<double> want = reference_blur(in, w, h, sigma);
    double worst = 0;
    for (std::size_t i = 0; i < want.size(); ++i)
      worst = std::max(worst, std::abs(got[i] - want[i]) / want[i]);
    std::printf("[ measured ] decimated, 23x17 with a spike, sigma %.2f: max relative error %.3g\n",
                sigma, worst);
    EXPECT_LE(worst, 5e-3) << "sigma " << sigma;
  }
}

TEST(GaussianBlur, ConstantStaysConstantUpToTheBorders) {
  for (const auto& [w, h] :
       {std::pair{37, 29}, std::pair{1, 50}, std::pair{50, 1}, std::pair{3, 2}}) {
    const std::vector<float> in(std::size_t(w) * h, 3.0f);
    for (double sigma : reinhard_sigmas()) {
      for (const GaussianBlurSettings& s : kAllMethods) {
        // The recursive filter's float sections carry more rounding than the FIR's taps.
        const float tol = s.method == GaussianMethod::deriche ? 1e-5f : 1e-6f;
        const std::vector<float> out = gaussian_blur(in, w, h, sigma, s);
        for (float v : out)
          ASSERT_NEAR(v, 3.0f, 3.0f * tol)
              << "sigma " << sigma << " " << to_string(s.method) << " " << w << "x" << h;
      }
    }
  }
}

TEST(GaussianBlur, ZeroStaysExactlyZero) {
  const int w = 41, h = 19;
  const std::vector<float> in(std::size_t(w) * h, 0.0f);
  for (double sigma : reinhard_sigmas())
    for (const GaussianBlurSettings& s : kAllMethods)
      for (float v : gaussian_blur(in, w, h, sigma, s)) ASSERT_EQ(v, 0.0f) << to_string(s.method);
}

TEST(GaussianBlur, FastMatchesExactOnSmoothImage) {
  const int w = 300, h = 160;
  const std::vector<float> in = smooth_plane(w, h);
  for (const GaussianBlurSettings& s : kFastMethods) {
    double worst = 0;
    for (double sigma : reinhard_sigmas()) {
      const double err = max_relative_error(gaussian_blur(in, w, h, sigma, s),
                                            gaussian_blur(in, w, h, sigma, kExact));
      std::printf("[ measured ] smooth, %s, sigma %.3f: fast vs exact max relative error %.3g\n",
                  to_string(s.method).data(), sigma, err);
      worst = std::max(worst, err);
      EXPECT_LE(err, 1e-3) << "sigma " << sigma << " " << to_string(s.method);
    }
    RecordProperty(std::string("smooth_max_relative_error_") + to_string(s.method).data(),
                   std::to_string(worst));
  }
}

TEST(GaussianBlur, FastMatchesExactOnThousandToOneEdge) {
  const int w = 256, h = 24;
  const std::vector<float> in = step_plane(w, h);
  for (const GaussianBlurSettings& s : kFastMethods) {
    for (double sigma : reinhard_sigmas()) {
      const double err = max_relative_error(gaussian_blur(in, w, h, sigma, s),
                                            gaussian_blur(in, w, h, sigma, kExact));
      std::printf(
          "[ measured ] 1:1000 edge, %s, sigma %.3f: fast vs exact max relative error %.3g\n",
          to_string(s.method).data(), sigma, err);
      // Below 2 both use the FIR; above it the recursive filter's fit of the Gaussian, or the
      // decimated chain's kernel, meets the 1000× brighter side in the Gaussian's tail.
      const double bound = sigma < s.direct_below_sigma          ? 2.5e-3
                           : s.method == GaussianMethod::deriche ? 0.1
                                                                 : 5e-2;
      EXPECT_LE(err, bound) << "sigma " << sigma << " " << to_string(s.method);
    }
  }
}

TEST(GaussianBlur, DecimatedMatchesExactAcrossSigmaAndSizes) {
  double worst_smooth = 0, worst_edge = 0;
  for (double sigma : decimated_sigmas()) {
    for (const auto& [w, h] : kAwkwardSizes) {
      const std::vector<float> smooth = smooth_plane(w, h);
      const double e = max_relative_error(gaussian_blur(smooth, w, h, sigma, kDecimated),
                                          gaussian_blur(smooth, w, h, sigma, kExact));
      EXPECT_LE(e, 1e-3) << "smooth, sigma " << sigma << ", " << w << "x" << h;
      worst_smooth = std::max(worst_smooth, e);
      for (bool across_x : {true, false})
        for (int at : {0, 1})
          for (bool bright_low : {true, false}) {
            const int n = across_x ? w : h;
            if (n < 2) continue;
            const std::vector<float> step = step_plane(w, h, across_x, n / 2 + at, bright_low);
            const double err = max_relative_error(gaussian_blur(step, w, h, sigma, kDecimated),
                                                  gaussian_blur(step, w, h, sigma, kExact));
            EXPECT_LE(err, 5e-2) << "edge, sigma " << sigma << ", " << w << "x" << h;
            worst_edge = std::max(worst_edge, err);
          }
    }
  }
  std::printf(
      "[ measured ] decimated, sigma 2.5 ... 60, %zu sizes: max relative error smooth "
      "%.3g, 1:1000 edge %.3g\n",
      std::size(kAwkwardSizes), worst_smooth, worst_edge);
}

TEST(GaussianBlur, NothingWrapsAroundTheBorders) {
  // A bright column at the left edge and a bright row at the top: the right column and bottom
  // row, farther than 10σ away, must stay dark (a circular convolution would give them ~half).
  // (10σ, not 8: at 8σ the recursive filter's tail, 1.5e-6 of its peak, times 1e4 is 5e-4.)
  const int w = 200, h = 180;
  for (const GaussianBlurSettings& s : kAllMethods) {
    std::vector<float> in(std::size_t(w) * h, 1.0f);
    for (int y = 0; y < h; ++y) in[std::size_t(y) * w] = 1e4f;
    for (int x = 0; x < w; ++x) in[std::size_t(x)] = 1e4f;
    const double sigma = 10.74;
    const std::vector<float> out = gaussian_blur(in, w, h, sigma, s);
    const int far = int(10 * sigma);  // skip the corners, which are near the other bright line
    for (int y = far; y < h; ++y)
      EXPECT_NEAR(out[std::size_t(y) * w + w - 1], 1.0f, 1e-4f) << to_string(s.method);
    for (int x = far; x < w; ++x)
      EXPECT_NEAR(out[std::size_t(h - 1) * w + x], 1.0f, 1e-4f) << to_string(s.method);
  }
}

TEST(GaussianBlur, TinyImagesAndHugeSigma) {
  for (const GaussianBlurSettings& s : kAllMethods) {
    const std::vector<float> one = {7.0f};
    EXPECT_FLOAT_EQ(gaussian_blur(one, 1, 1, 1000.0, s)[0], 7.0f);
    const std::vector<float> nine = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    const std::vector<float> out = gaussian_blur(nine, 3, 3, 1000.0, s);
    for (float v : out) EXPECT_NEAR(v, 5.0f, 1e-3f) << to_string(s.method);  // ≈ the mean
    const std::vector<float> row = gaussian_blur(nine, 9, 1, 0.25, s);
    for (int i = 0; i < 9; ++i) EXPECT_NEAR(row[std::size_t(i)], nine[std::size_t(i)], 0.01f);
  }
  const std::vector<float> nine = {1, 2, 3, 4, 5, 6, 7, 8, 9};
  EXPECT_EQ(gaussian_blur(nine, 3, 3, 0.0), nine);  // σ = 0: identity
}

TEST(GaussianBlur, BlurSetGivesTheSingleBlursBitForBit) {
  // The set keeps the decimated planes from one σ to the next: the results must not depend on
  // which σ came first, nor on whether the caller lends scratch.
  const int w = 131, h = 77;
  const std::vector<float> in = smooth_plane(w, h);
  for (const GaussianBlurSettings& s : kFastMethods)
    for (bool reversed : {false, true})
      for (bool lend : {false, true}) {
        std::vector<double> order = reinhard_sigmas();
        if (reversed) std::reverse(order.begin(), order.end());
        std::vector<float> scratch(lend ? in.size() : 0);
        GaussianBlurSet set(in, w, h, s, scratch);
        for (double sigma : order) {
          std::vector<float> got(in.size());
          set.blur(sigma, got);
          ASSERT_EQ(got, gaussian_blur(in, w, h, sigma, s))
              << to_string(s.method) << " sigma " << sigma << (reversed ? " reversed" : "");
        }
      }
}

TEST(GaussianBlur, FirRowsGiveTheFirBlursBitForBit) {
  // Several FIRs in one pass, row by row (reinhard-local's small scales): each row the blur's own
  // row, on sizes with one strip, several strips (64 rows each) and radii past the image.
  for (const auto& [w, h] : {std::pair{131, 77}, std::pair{9, 200}, std::pair{1, 70}, std::pair{70, 1},
                             std::pair{3, 2}}) {
    std::vector<float> in = step_plane(w, h);
    for (std::size_t k = 0; k < in.size(); k += 7) in[k] *= 3.0f;  // not constant along columns
    for (const GaussianBlurSettings& s : kFastMethods) {
      GaussianBlurSet set(in, w, h, s);
      std::vector<double> sigmas;
      for (double sigma : reinhard_sigmas())
        if (set.is_fir(sigma)) sigmas.push_back(sigma);
      ASSERT_EQ(sigmas.size(), 5u) << to_string(s.method);  // 0.25 … 1.64: below 2 px
      std::vector<std::vector<float>> got(sigmas.size(), std::vector<float>(in.size(), -1.0f));
      std::vector<int> seen(std::size_t(h), 0);
      set.fir_rows(sigmas, [&](int y, const float* const* rows) {
        ++seen[std::size_t(y)];
        for (std::size_t j = 0; j < sigmas.size(); ++j)
          std::copy_n(rows[j], w, got[j].begin() + std::ptrdiff_t(y) * w);
      });
      EXPECT_EQ(seen, std::vector<int>(std::size_t(h), 1)) << w << "x" << h;
      for (std::size_t j = 0; j < sigmas.size(); ++j)
        EXPECT_EQ(got[j], gaussian_blur(in, w, h, sigmas[j], s))
            << w << "x" << h << " " << to_string(s.method) << " sigma " << sigmas[j];
    }
  }
  // Which σ are FIRs: those below direct_below_sigma (deriche) or with no decimation level
  // (decimated); never for the exact method or σ <= 0.
  const std::vector<float> in = smooth_plane(8, 8);
  EXPECT_TRUE(GaussianBlurSet(in, 8, 8, kDecimated).is_fir(1.64));
  EXPECT_FALSE(GaussianBlurSet(in, 8, 8, kDecimated).is_fir(2.62));
  EXPECT_TRUE(GaussianBlurSet(in, 8, 8, kDeriche).is_fir(1.9));
  EXPECT_FALSE(GaussianBlurSet(in, 8, 8, kDeriche).is_fir(2.0));
  EXPECT_FALSE(GaussianBlurSet(in, 8, 8, kExact).is_fir(0.5));
  EXPECT_FALSE(GaussianBlurSet(in, 8, 8, kDecimated).is_fir(0.0));
}

TEST(GaussianBlur, ParsesMethodNamesAndChecksSettings) {
  EXPECT_EQ(parse_gaussian_method("direct", "--gaussian"), GaussianMethod::direct);
  EXPECT_EQ(parse_gaussian_method("deriche", "--gaussian"), GaussianMethod::deriche);
  EXPECT_EQ(parse_gaussian_method("decimated", "--gaussian"), GaussianMethod::decimated);
  EXPECT_EQ(to_string(GaussianMethod::decimated), "decimated");
  EXPECT_THROW(parse_gaussian_method("fft", "--gaussian"), std::exception);
  EXPECT_EQ(GaussianBlurSettings{}.method, GaussianMethod::decimated);
  GaussianBlurSettings s;
  s.min_coarse_sigma = 0.5;  // a plane blurred below 1 px of its own: not the Gaussian any more
  const std::vector<float> in(64, 1.0f);
  EXPECT_THROW(gaussian_blur(in, 8, 8, 4.0, s), UserError);
}

}  // namespace
}  // namespace darkroom
