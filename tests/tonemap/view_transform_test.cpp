// The display view transforms (agx.h, pbr_neutral.h, aces.h) against values computed here from
// their published definitions: the Khronos PBR Neutral specification's formulas, Hill's matrices
// and rational fit, and for AgX the SB2383 / AgX_LUT_Gen matrices and Jed Smith's sigmoid, whose
// scales the tests find by bisection instead of the library's closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "common/error.h"
#include "tonemap/aces.h"
#include "tonemap/agx.h"
#include "tonemap/pbr_neutral.h"
#include "tonemap/tone_operators.h"

namespace darkroom {
namespace {

using Colour = std::array<double, 3>;

Colour apply(void (*pixel)(const float*, float*), const Colour& in) {
  const float f[3] = {float(in[0]), float(in[1]), float(in[2])};
  float out[3];
  pixel(f, out);
  return {out[0], out[1], out[2]};
}

void expect_colour(const Colour& got, const Colour& want, double tolerance) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], want[i], tolerance) << "channel " << i;
}

Colour times(const double m[3][3], const Colour& v) {
  Colour out{};
  for (int i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return out;
}

// ---- Khronos PBR Neutral: the specification's cases, worked by hand ----------------------------

// The specification: f = x - x^2 / (4 F90) for x = min(R,G,B) <= 2 F90, else F90; p = max(c - f);
// under Ks = 0.76 the output is c - f; above, (c - f) (p_n / p) g + p_n (1 - g).
Colour pbr_neutral_by_the_specification(const Colour& c) {
  const double f90 = 0.04, ks = 0.8 - f90, kd = 0.15;
  const double x = std::min({c[0], c[1], c[2]});
  const double f = x <= 2 * f90 ? x - x * x / (4 * f90) : f90;
  const double p = std::max({c[0], c[1], c[2]}) - f;
  Colour out{c[0] - f, c[1] - f, c[2] - f};
  if (p <= ks) return out;
  const double pn = 1 - (1 - ks) * (1 - ks) / (p + 1 - 2 * ks);
  const double g = 1 / (kd * (p - pn) + 1);
  for (double& v : out) v = v * (pn / p) * g + pn * (1 - g);
  return out;
}

TEST(PbrNeutral, MatchesTheSpecification) {
  // Under the knee the colour only loses the offset: 0.18 grey shows as 0.14.
  expect_colour(apply(pbr_neutral_pixel, {0.18, 0.18, 0.18}), {0.14, 0.14, 0.14}, 1e-6);
  expect_colour(apply(pbr_neutral_pixel, {0.5, 0.3, 0.2}), {0.46, 0.26, 0.16}, 1e-6);
  // The toe: min = 0.02, f = 0.02 - 0.0004 / 0.16 = 0.0175.
  expect_colour(apply(pbr_neutral_pixel, {0.3, 0.05, 0.02}), {0.2825, 0.0325, 0.0025}, 1e-6);
  // Over the knee: p = 1.96, p_n = 1 - 0.0576 / 1.44 = 0.96, g = 1 / 1.15.
  const double g = 1 / 1.15;
  const Colour over{1.96 * 0.96 / 1.96 * g + 0.96 * (1 - g), 0.96 * 0.96 / 1.96 * g + 0.96 * (1 - g),
                    0.46 * 0.96 / 1.96 * g + 0.96 * (1 - g)};
  expect_colour(apply(pbr_neutral_pixel, {2.0, 1.0, 0.5}), over, 1e-6);
  for (const Colour& c : {Colour{0, 0, 0}, Colour{0.07, 0.9, 3}, Colour{40, 20, 1}, Colour{0.7, 0.76, 0.8}, Colour{1e4, 1e4, 1e4}})
    expect_colour(apply(pbr_neutral_pixel, c), pbr_neutral_by_the_specification(c), 2e-6);
  // Black stays black, and a very bright white tends to white.
  expect_colour(apply(pbr_neutral_pixel, {0, 0, 0}), {0, 0, 0}, 0);
  EXPECT_GT(apply(pbr_neutral_pixel, {1e4, 1e4, 1e4})[0], 0.9999);
}

// ---- ACES, Hill's fit --------------------------------------------------------------------------

constexpr double kHillInput[3][3] = {{0.59719, 0.35458, 0.04823}, {0.07600, 0.90834, 0.01566}, {0.02840, 0.13383, 0.83777}};
constexpr double kHillOutput[3][3] = {{1.60475, -0.53108, -0.07367}, {-0.10208, 1.10813, -0.00605}, {-0.00327, -0.07276, 1.07602}};

Colour hill_by_its_definition(const Colour& c) {
  Colour v = times(kHillInput, c);
  for (double& x : v) x = (x * (x + 0.0245786) - 0.000090537) / (x * (0.983729 * x + 0.4329510) + 0.238081);
  Colour out = times(kHillOutput, v);
  for (double& x : out) x = std::clamp(x, 0.0, 1.0);
  return out;
}

TEST(Aces, MatchesHillsFit) {
  // Grey stays grey (the matrices' rows sum to 1, to 1e-5): 0.18 -> 0.036734 / 0.347885.
  const double grey = (0.18 * 0.2045786 - 0.000090537) / (0.18 * (0.983729 * 0.18 + 0.4329510) + 0.238081);
  EXPECT_NEAR(grey, 0.105591, 1e-6);
  expect_colour(apply(aces_pixel, {0.18, 0.18, 0.18}), {grey, grey, grey}, 1e-5);
  for (const Colour& c : {Colour{1.0, 0.2, 0.05}, Colour{0.02, 0.3, 0.9}, Colour{5, 4, 3}, Colour{0.001, 0.002, 0.0005}, Colour{100, 0, 0}})
    expect_colour(apply(aces_pixel, c), hill_by_its_definition(c), 2e-6);
  expect_colour(apply(aces_pixel, {0, 0, 0}), {0, 0, 0}, 0);  // the fit's -0.00038 at 0, clamped
  expect_colour(apply(aces_pixel, {1e3, 1e3, 1e3}), {1, 1, 1}, 1e-4);
}

// ---- AgX ---------------------------------------------------------------------------------------

constexpr double kPivotX = 10.0 / 16.5;
const double kPivotY = std::pow(0.18, 1 / 2.4);

double hyperbolic(double t) { return t / std::pow(1 + std::pow(t, 1.5), 1 / 1.5); }

// A branch of Jed Smith's sigmoid, y = y_p + k h(2.4 (x - x_p) / k), whose scale k is found by
// bisection so that the branch passes through its end point (0, 0) or (1, 1).
std::function<double(double)> sigmoid_branch(double end_x, double end_y) {
  auto at = [](double k, double x) { return kPivotY + k * hyperbolic(2.4 * (x - kPivotX) / k); };
  double lo = end_x > kPivotX ? 1e-3 : -100.0, hi = end_x > kPivotX ? 100.0 : -1e-3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    // The branch's value at its end point rises with k on both branches (k < 0 for the toe).
    (at(mid, end_x) < end_y ? lo : hi) = mid;
  }
  const double k = 0.5 * (lo + hi);
  return [=](double x) { return at(k, x); };
}

TEST(Agx, SigmoidPassesThroughItsPivotAndEndsWithItsSlope) {
  const auto toe = sigmoid_branch(0, 0), shoulder = sigmoid_branch(1, 1);
  EXPECT_NEAR(toe(0), 0, 1e-12);
  EXPECT_NEAR(shoulder(1), 1, 1e-12);
  EXPECT_NEAR(agx_sigmoid(kPivotX), kPivotY, 1e-12);
  EXPECT_NEAR(agx_sigmoid(0), 0, 1e-9);
  EXPECT_NEAR(agx_sigmoid(1), 1, 1e-9);
  const double h = 1e-6;
  EXPECT_NEAR((agx_sigmoid(kPivotX + h) - agx_sigmoid(kPivotX - h)) / (2 * h), 2.4, 1e-5);
  for (double x = 0; x <= 1.5; x += 0.0625) {
    SCOPED_TRACE(x);
    EXPECT_NEAR(agx_sigmoid(x), x < kPivotX ? toe(x) : shoulder(x), 1e-9);
  }
}

// Blender 4's matrices: Rec.709 -> Rec.2020 (BT.2087), the inset, the outset's forward matrix.
constexpr double kTo2020[3][3] = {{0.6274039, 0.3292830, 0.0433131}, {0.0690973, 0.9195404, 0.0113623}, {0.0163914, 0.0880133, 0.8955953}};
constexpr double kInset[3][3] = {{0.856627153315983, 0.0951212405381588, 0.0482516061458583},
                                 {0.137318972929847, 0.761241990602591, 0.101439036467562},
                                 {0.11189821299995, 0.0767994186031903, 0.811302368396859}};
constexpr double kOutsetForward[3][3] = {{0.899796955911611, 0.0871996192028351, 0.013003424885555},
                                         {0.11142098895748, 0.875575586156966, 0.0130034248855548},
                                         {0.11142098895748, 0.0871996192028349, 0.801379391839686}};

// Solves m x = b (Cramer's rule): the outset and Rec.2020 -> Rec.709 applied as inverses.
Colour solve(const double m[3][3], const Colour& b) {
  auto det = [](const double a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
           a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  Colour x{};
  for (int c = 0; c < 3; ++c) {
    double a[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) a[i][j] = j == c ? b[i] : m[i][j];
    x[c] = det(a) / det(m);
  }
  return x;
}

double hsv_hue(const Colour& c) {
  const double hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
  if (hi == lo) return 0;
  double h = hi == c[0] ? std::fmod((c[1] - c[2]) / (hi - lo) + 6, 6.0) : hi == c[1] ? (c[2] - c[0]) / (hi - lo) + 2 : (c[0] - c[1]) / (hi - lo) + 4;
  return h / 6;
}

// The same hue at another angle, keeping max and min (HSV value and saturation).
Colour with_hue(const Colour& c, double hue) {
  const double hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]});
  Colour out{};
  for (int i = 0; i < 3; ++i) {  // the hexcone: each channel a clamped triangle wave of the hue
    const double k = std::fmod(5.0 - 2.0 * i + hue * 6, 6.0);
    out[i] = hi - (hi - lo) * std::clamp(std::min(k, 4 - k), 0.0, 1.0);
  }
  return out;
}

Colour agx_by_its_definition(const Colour& rec709) {
  const Colour inset = times(kInset, times(kTo2020, rec709));
  Colour formed{};
  for (int i = 0; i < 3; ++i) {
    const double stops = std::clamp(std::log2(inset[i] / 0.18), -10.0, 15.0);
    formed[i] = std::pow(agx_sigmoid((stops + 10) / 16.5), 2.4);
  }
  double shift = hsv_hue(formed) - hsv_hue(inset);
  shift -= std::round(shift);
  const Colour restored = with_hue(formed, std::fmod(hsv_hue(inset) + 0.4 * shift + 1, 1.0));
  Colour out = solve(kTo2020, solve(kOutsetForward, restored));
  for (double& v : out) v = std::clamp(v, 0.0, 1.0);
  return out;
}

void agx_exact(const float* in, float* out) { agx_pixel(in, out, true); }

TEST(Agx, MatchesItsDefinition) {
  // Middle grey stays 0.18; +6.5 stops is white; -10 stops is black.
  expect_colour(apply(agx_exact, {0.18, 0.18, 0.18}), {0.18, 0.18, 0.18}, 2e-6);
  const double white = 0.18 * std::exp2(6.5);
  expect_colour(apply(agx_exact, {white, white, white}), {1, 1, 1}, 2e-6);
  expect_colour(apply(agx_exact, {0, 0, 0}), {0, 0, 0}, 1e-9);
  for (const Colour& c : {Colour{1.0, 0.2, 0.05}, Colour{0.02, 0.3, 0.9}, Colour{5, 4, 3}, Colour{0.01, 0.004, 0.002},
                          Colour{0.9, 0.05, 0.3}, Colour{40, 2, 0.5}, Colour{0.3, 0.8, 0.1}})
    expect_colour(apply(agx_exact, c), agx_by_its_definition(c), 1e-5);
}

// The fast path's table against the curve it tabulates, and the whole transform against --exact.
TEST(Agx, TableMatchesTheCurve) {
  double worst = 0;
  for (int i = 0; i <= 200000; ++i) {
    const double x = 25.0 / 16.5 * i / 200000.0;  // the encoded domain, -10 ... +15 stops
    worst = std::max(worst, std::abs(agx_formation(x, false) - agx_formation(x, true)));
  }
  EXPECT_LT(worst, 1e-6);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> stops(-14.0f, 18.0f);
  for (int i = 0; i < 20000; ++i) {
    const float in[3] = {0.18f * std::exp2(stops(rng)), 0.18f * std::exp2(stops(rng)), 0.18f * std::exp2(stops(rng))};
    float fast[3], exact[3];
    agx_pixel(in, fast, false);
    agx_pixel(in, exact, true);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(fast[c], exact[c], 2e-6) << in[0] << " " << in[1] << " " << in[2];
  }
}

// ---- all three ---------------------------------------------------------------------------------

TEST(ViewTransforms, ExposureMultipliesTheInputByTwoToTheStops) {
  Image image = Image::rgb(4, 1);
  image.pixels = {0.01f, 0.02f, 0.03f, 0.2f, 0.1f, 0.05f, 1.5f, 0.3f, 0.9f, 6.0f, 7.0f, 8.0f};
  Image doubled = image;
  for (float& v : doubled.pixels) v *= 2;
  for (ToneOperator op : {ToneOperator::agx, ToneOperator::pbr_neutral, ToneOperator::aces}) {
    SCOPED_TRACE(std::string(to_string(op)));
    OperatorSettings settings, plus_one;
    plus_one.agx.exposure_stops = plus_one.pbr_neutral.exposure_stops = plus_one.aces.exposure_stops = 1;
    Image a = image, b = doubled;
    apply_operator(op, a, plus_one);
    apply_operator(op, b, settings);
    EXPECT_EQ(a.pixels, b.pixels);
    EXPECT_NE(a.pixels, image.pixels);
    plus_one.agx.exposure_stops = plus_one.pbr_neutral.exposure_stops = plus_one.aces.exposure_stops = NAN;
    EXPECT_THROW(apply_operator(op, a, plus_one), UserError);
  }
}

TEST(ViewTransforms, AlphaPassesAndOutputStaysInTheDisplayRange) {
  Image image = Image::rgba(3, 1);
  image.pixels = {0.0f, 0.0f, 0.0f, 0.25f, 1e6f, 3.0f, 0.0f, 1.0f, 0.5f, 0.18f, 0.02f, 0.0f};
  for (ToneOperator op : {ToneOperator::agx, ToneOperator::pbr_neutral, ToneOperator::aces}) {
    SCOPED_TRACE(std::string(to_string(op)));
    EXPECT_TRUE(is_view_transform(op));
    Image out = image;
    apply_operator(op, out, {});
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(out.pixels[4 * i + 3], image.pixels[4 * i + 3]);
      for (int c = 0; c < 3; ++c) {
        EXPECT_GE(out.pixels[4 * i + c], 0.0f);
        EXPECT_LE(out.pixels[4 * i + c], 1.0f);
      }
    }
  }
  EXPECT_FALSE(is_view_transform(ToneOperator::durand));
}

}  // namespace
}  // namespace darkroom
