// AgX with Blender 4's parameters. See agx.h for the steps.
#include "tonemap/agx.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>
#include <vector>

namespace darkroom {

namespace {

using Matrix = double[3][3];

// ITU-R BT.2087: linear Rec.709 → linear Rec.2020, and its inverse.
constexpr Matrix kRec709To2020 = {{0.6274039, 0.3292830, 0.0433131},
                                  {0.0690973, 0.9195404, 0.0113623},
                                  {0.0163914, 0.0880133, 0.8955953}};
constexpr Matrix kRec2020To709 = {{1.6604910, -0.5876411, -0.0728499},
                                  {-0.1245505, 1.1328999, -0.0083494},
                                  {-0.0181508, -0.1005789, 1.1187297}};
// SB2383's inset, rotate [3, −1, −2] and inset [0.4, 0.22, 0.13], as AgX_LUT_Gen gives it.
constexpr Matrix kInset = {{0.856627153315983, 0.0951212405381588, 0.0482516061458583},
                           {0.137318972929847, 0.761241990602591, 0.101439036467562},
                           {0.11189821299995, 0.0767994186031903, 0.811302368396859}};
// The inverse of SB2383's rotate [0, 0, 0], inset [0.4, 0.22, 0.04] matrix
// {{0.899796955911611, 0.0871996192028351, 0.013003424885555},
//  {0.11142098895748, 0.875575586156966, 0.0130034248855548},
//  {0.11142098895748, 0.0871996192028349, 0.801379391839686}}, inverted in exact arithmetic.
constexpr Matrix kOutset = {{1.1271005818144366, -0.11060664309660322, -0.016493938717834569},
                            {-0.14132976349843826, 1.1578237022162718, -0.016493938717834253},
                            {-0.14132976349843823, -0.11060664309660291, 1.2519364065950402}};

// The log2 encoding: −10 … +6.5 stops around middle grey onto [0, 1]; Blender's LUT domain
// ends at +15 stops.
constexpr double kMiddleGrey = 0.18, kLowStops = -10.0, kHighStops = 6.5, kDomainStops = 15.0;
// The sigmoid: pivot, slope and the powers of toe and shoulder; the power back to linear.
const double kPivotX = -kLowStops / (kHighStops - kLowStops);
const double kPivotY = std::pow(kMiddleGrey, 1.0 / 2.4);
constexpr double kSlope = 2.4, kToePower = 1.5, kShoulderPower = 1.5, kLinearise = 2.4;
constexpr double kHueRestored = 0.6;  // Blender's "40% per-channel shifts"

void multiply(const Matrix& m, const double v[3], double out[3]) {
  for (int i = 0; i < 3; ++i) out[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
}

// The scale k of a sigmoid branch y = y_p + k·h(s (x − x_p) / k), h(t) = t / (1 + t^p)^(1/p),
// that reaches the branch's end point dx, dy away from the pivot (Jed Smith's sigmoid).
double branch_scale(double dx, double dy, double power) {
  return std::pow(std::pow(kSlope * dx, -power) * (std::pow(kSlope * dx / dy, power) - 1), -1 / power);
}

// t / (1 + t^p)^(1/p) for the powers AgX uses, p = 1.5: t^1.5 = t·sqrt(t) and x^(1/1.5) =
// cbrt(x²), the same numbers as std::pow to rounding at a fraction of its cost (agx was 40 times
// slower than pbr-neutral with std::pow).
double hyperbolic(double t, double power) {
  assert(power == 1.5);
  const double x = 1 + t * std::sqrt(t);
  return t / std::cbrt(x * x);
}

struct Hsv {
  double h, s, v;
};
Hsv to_hsv(const double c[3]) {
  const double hi = std::max({c[0], c[1], c[2]}), lo = std::min({c[0], c[1], c[2]}), chroma = hi - lo;
  Hsv out{0, hi > 0 ? chroma / hi : 0, hi};
  if (chroma > 0) {
    double h = hi == c[0] ? (c[1] - c[2]) / chroma : hi == c[1] ? (c[2] - c[0]) / chroma + 2 : (c[0] - c[1]) / chroma + 4;
    out.h = (h < 0 ? h + 6 : h) / 6;
  }
  return out;
}
void from_hsv(const Hsv& hsv, double c[3]) {
  const double h = hsv.h * 6, chroma = hsv.v * hsv.s;
  const double x = chroma * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = hsv.v - chroma;
  const int sector = std::min(5, int(h));
  const double rgb[6][3] = {{chroma, x, 0}, {x, chroma, 0}, {0, chroma, x}, {0, x, chroma}, {x, 0, chroma}, {chroma, 0, x}};
  for (int i = 0; i < 3; ++i) c[i] = rgb[sector][i] + m;
}

// Step 3's curve after the log2 encoding: the sigmoid, then the power back to linear.
double formation(double x);

// The fast path: formation() at 4096 nodes over the encoded domain [0, 25/16.5], interpolated
// linearly; measured against formation() its largest difference is under 1e-6 (agx_test.cpp),
// and agx takes 0.62 s instead of 1.67 s on oei_GoldenGate.exr (1.1 Mpx, 2 cores at load 20).
constexpr int kNodes = 4096;
const double kDomainTop = (kDomainStops - kLowStops) / (kHighStops - kLowStops);
const std::vector<double>& formation_table() {
  static const std::vector<double> table = [] {
    std::vector<double> t(kNodes + 1);
    for (int i = 0; i <= kNodes; ++i) t[std::size_t(i)] = formation(kDomainTop * i / kNodes);
    return t;
  }();
  return table;
}
double formation_tabulated(double x) {
  const std::vector<double>& table = formation_table();
  const double at = std::clamp(x, 0.0, kDomainTop) * (kNodes / kDomainTop);
  const int i = std::min(kNodes - 1, int(at));
  const double f = at - i;
  return table[std::size_t(i)] + f * (table[std::size_t(i) + 1] - table[std::size_t(i)]);
}

}  // namespace

double agx_sigmoid(double x) {
  static const double toe = -branch_scale(kPivotX, kPivotY, kToePower);
  static const double shoulder = branch_scale(1 - kPivotX, 1 - kPivotY, kShoulderPower);
  if (x < kPivotX) return kPivotY + toe * hyperbolic(kSlope * (x - kPivotX) / toe, kToePower);
  return kPivotY + shoulder * hyperbolic(kSlope * (x - kPivotX) / shoulder, kShoulderPower);
}

namespace {
double formation(double x) { return std::pow(std::max(agx_sigmoid(x), 0.0), kLinearise); }
}  // namespace

double agx_formation(double x, bool exact) { return exact ? formation(x) : formation_tabulated(x); }

void agx_pixel(const float in[3], float out[3], bool exact) {
  const double rec709[3] = {std::max(in[0], 0.0f), std::max(in[1], 0.0f), std::max(in[2], 0.0f)};
  double rec2020[3], inset[3], formed[3];
  multiply(kRec709To2020, rec709, rec2020);
  multiply(kInset, rec2020, inset);
  constexpr double kLowest = kMiddleGrey * 0.0009765625;  // 2^−10 · 0.18: log2 encodes it as 0
  for (int i = 0; i < 3; ++i) {
    const double stops = std::log2(std::max(inset[i], kLowest) / kMiddleGrey);
    const double x = (std::min(stops, kDomainStops) - kLowStops) / (kHighStops - kLowStops);
    formed[i] = exact ? formation(x) : formation_tabulated(x);
  }
  // Restore 60% of the hue the inset colour had, along the shorter way round the hue circle.
  const Hsv before = to_hsv(inset);
  Hsv after = to_hsv(formed);
  double shift = after.h - before.h;
  shift -= std::round(shift);  // into [−0.5, 0.5]
  after.h = before.h + (1 - kHueRestored) * shift;
  after.h -= std::floor(after.h);
  from_hsv(after, formed);
  double outset[3], display[3];
  multiply(kOutset, formed, outset);
  multiply(kRec2020To709, outset, display);
  for (int i = 0; i < 3; ++i) out[i] = float(std::clamp(display[i], 0.0, 1.0));
}

Attributes agx(const Image& image, const AgxParams& params, Image& out) {
  const bool exact = params.exact;
  Attributes used = apply_view_transform(image, params, "agx",
                                         [exact](const float* in, float* o) { agx_pixel(in, o, exact); }, out);
  used["agx:evaluation"] = std::string(exact ? "direct" : "table");
  return used;
}

ToneMapped agx(const Image& image, const AgxParams& params) {
  ToneMapped result;
  result.parameters = agx(image, params, result.image);
  return result;
}

}  // namespace darkroom
