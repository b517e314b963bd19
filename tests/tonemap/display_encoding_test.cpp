// Display encodings and 8-bit quantisation.
#include "tonemap/display_encoding.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

double srgb(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055; }

TEST(DisplayEncoding, SrgbMatchesTheStandard) {
  for (double x : {0.0, 0.001, 0.0031308, 0.01, 0.18, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(encode_srgb(float(x)), srgb(x), 2e-6) << x;
  }
  EXPECT_NEAR(encode_srgb(0.18f), 0.46135612, 1e-6);
  EXPECT_EQ(encode_srgb(1.0f), 1.0f);
  EXPECT_EQ(encode_srgb(0.0f), 0.0f);
}

TEST(DisplayEncoding, ClampsFirstAndIsNanSafe) {
  EXPECT_EQ(encode_srgb(kNaN), 0.0f);
  EXPECT_EQ(encode_srgb(-2.0f), 0.0f);
  EXPECT_EQ(encode_srgb(7.0f), 1.0f);
  EXPECT_EQ(encode_srgb(kInf), 1.0f);
  EXPECT_EQ(encode_srgb(-kInf), 0.0f);
  EXPECT_EQ(encode_gamma(kNaN, 0.5f), 0.0f);
  const DragoTransfer t = resolve_drago_transfer({});
  EXPECT_EQ(encode_drago(kNaN, t), 0.0f);
  EXPECT_EQ(encode_drago(3.0f, t), 1.0f);
}

TEST(DisplayEncoding, PlainGamma) {
  EXPECT_NEAR(encode_gamma(0.25f, 0.5f), 0.5, 1e-7);
  EXPECT_NEAR(encode_gamma(0.18f, float(1 / 2.2)), std::pow(0.18, 1 / 2.2), 1e-6);
}

TEST(DisplayEncoding, DragoTransferIsRec709AtGammaTwo) {
  DisplayEncodingParams p;
  p.encoding = DisplayEncoding::drago;
  p.gamma = 2.0;
  const DragoTransfer t = resolve_drago_transfer(p);
  EXPECT_DOUBLE_EQ(t.start, 0.018);
  EXPECT_DOUBLE_EQ(t.slope, 4.5);
  EXPECT_NEAR(encode_drago(0.01f, t), 0.045, 1e-7);
  EXPECT_NEAR(encode_drago(0.5f, t), 1.099 * std::pow(0.5, 0.45) - 0.099, 1e-6);
  EXPECT_NEAR(encode_drago(1.0f, t), 1.0, 1e-6);
}

TEST(DisplayEncoding, DragoTransferDefaultsAndContinuity) {
  const DragoTransfer t = resolve_drago_transfer({});  // gamma 2.2
  EXPECT_DOUBLE_EQ(t.gamma, 2.2);
  EXPECT_NEAR(t.start, 0.012, 1e-12);
  EXPECT_NEAR(t.slope, 6.75, 1e-12);
  // The toe meets the power segment (to within 1e-4 of a unit).
  const double power_at_start = 1.099 * std::pow(t.start, 0.9 / 2.2) - 0.099;
  EXPECT_NEAR(t.slope * t.start, power_at_start, 1e-4);
  float previous = -1;
  for (int i = 0; i <= 10000; ++i) {
    const float v = encode_drago(float(i) / 10000, t);
    EXPECT_GE(v, previous) << i;
    previous = v;
  }
  EXPECT_NEAR(encode_drago(0.5f, t), 1.099 * std::pow(0.5, 0.9 / 2.2) - 0.099, 1e-6);
  // Gamma below 2 and explicit parameters.
  DisplayEncodingParams p;
  p.gamma = 1.8;
  EXPECT_NEAR(resolve_drago_transfer(p).start, 0.018 * 1.5, 1e-12);
  EXPECT_NEAR(resolve_drago_transfer(p).slope, 4.5 / 1.5, 1e-12);
  p.start = 0.05;
  const DragoTransfer given = resolve_drago_transfer(p);
  EXPECT_NEAR(given.slope * 0.05, 1.099 * std::pow(0.05, 0.9 / 1.8) - 0.099, 1e-12);  // continuous
  p.slope = 3.0;
  EXPECT_EQ(resolve_drago_transfer(p).slope, 3.0);
  p.start = 2.0;
  EXPECT_THROW(resolve_drago_transfer(p), UserError);
}

TEST(DisplayEncoding, EncodesRgbInPlaceAndLeavesAlpha) {
  Image img = Image::rgba(2, 1);
  img.pixels = {0.18f, 2.0f, kNaN, 0.4f, 0.0f, 1.0f, 0.5f, 0.9f};
  encode_display(img, {});
  EXPECT_NEAR(img.pixels[0], srgb(0.18), 2e-6);
  EXPECT_EQ(img.pixels[1], 1.0f);
  EXPECT_EQ(img.pixels[2], 0.0f);
  EXPECT_EQ(img.pixels[3], 0.4f);
  EXPECT_EQ(img.pixels[7], 0.9f);
  Image lin = testing::rgb_image(1, 1, {-1.0f, 0.3f, 5.0f});
  DisplayEncodingParams p;
  p.encoding = DisplayEncoding::linear;
  encode_display(lin, p);
  EXPECT_EQ(lin.pixels, (std::vector<float>{0.0f, 0.3f, 1.0f}));
  p.encoding = DisplayEncoding::gamma;
  p.gamma = 0;
  EXPECT_THROW(encode_display(lin, p), UserError);
}

TEST(DisplayEncoding, ParsingAndAttributes) {
  EXPECT_EQ(parse_display_encoding("srgb"), DisplayEncoding::srgb);
  EXPECT_EQ(parse_display_encoding("gamma"), DisplayEncoding::gamma);
  EXPECT_EQ(parse_display_encoding("linear"), DisplayEncoding::linear);
  EXPECT_EQ(parse_display_encoding("drago"), DisplayEncoding::drago);
  EXPECT_THROW(parse_display_encoding("rec709"), UserError);
  DisplayEncodingParams p;
  p.encoding = DisplayEncoding::drago;
  const Attributes a = display_encoding_attributes(p);
  EXPECT_EQ(std::get<std::string>(a.at("encoding")), "drago");
  EXPECT_NEAR(std::get<double>(a.at("encoding:start")), 0.012, 1e-12);
  EXPECT_EQ(display_encoding_attributes({}).size(), 1u);
}

TEST(DisplayEncoding, ImagePathMatchesTheScalarFunctions) {
  // Every float step from 2^-30 to 1 at 1/64-stop spacing, plus values around the sRGB and Drago
  // breakpoints, the ends, and out-of-range samples; RGB and RGBA.
  std::vector<float> values = {0.0f, 1.0f, -1.0f, 2.0f, kNaN, kInf, 0.0031308f, 0.00313f, 0.00314f, 0.012f, 0.018f};
  for (int k = -30 * 64; k <= 0; ++k) values.push_back(float(std::exp2(k / 64.0)));
  while (values.size() % 12 != 0) values.push_back(0.5f);
  for (int channels : {3, 4}) {
    for (DisplayEncoding encoding : {DisplayEncoding::srgb, DisplayEncoding::gamma, DisplayEncoding::linear,
                                     DisplayEncoding::drago}) {
      Image img = channels == 3 ? Image::rgb(int(values.size() / 3), 1) : Image::rgba(int(values.size() / 4), 1);
      img.pixels.assign(values.begin(), values.end());
      DisplayEncodingParams p;
      p.encoding = encoding;
      p.gamma = encoding == DisplayEncoding::gamma ? 1.8 : 2.2;
      encode_display(img, p);
      const DragoTransfer t = resolve_drago_transfer(p);
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (channels == 4 && i % 4 == 3) {
          if (std::isnan(values[i])) {
            EXPECT_TRUE(std::isnan(img.pixels[i]));
          } else {
            EXPECT_EQ(img.pixels[i], values[i]) << "alpha untouched";
          }
          continue;
        }
        float want = 0;
        switch (encoding) {
          case DisplayEncoding::srgb: want = encode_srgb(values[i]); break;
          case DisplayEncoding::gamma: want = encode_gamma(values[i], float(1 / 1.8)); break;
          case DisplayEncoding::linear: want = std::isnan(values[i]) ? 0.0f : std::clamp(values[i], 0.0f, 1.0f); break;
          case DisplayEncoding::drago: want = encode_drago(values[i], t); break;
        }
        EXPECT_NEAR(img.pixels[i], want, 1e-6) << to_string(encoding) << " x = " << values[i];
      }
    }
  }
}

// The encodings evaluate powers as 2^(p log2 c) (fast_math.h), not with powf: against the
// standards' formulas in double, over a dense sweep of [0, 1], they stay within 5e-7 (absolute on
// values <= 1), and their 8-bit codes equal the exact codes wherever the exact value is not within
// 5e-7 of a rounding boundary.
TEST(DisplayEncoding, PowersMatchDoublePrecisionFormulas) {
  DisplayEncodingParams drago_params;
  drago_params.encoding = DisplayEncoding::drago;
  const DragoTransfer t = resolve_drago_transfer(drago_params);
  const auto exact_drago = [&](double c) {
    return std::clamp(c <= t.start ? t.slope * c : 1.099 * std::pow(c, 0.9 / t.gamma) - 0.099, 0.0, 1.0);
  };
  double worst_srgb = 0, worst_gamma = 0, worst_drago = 0;
  int code_mismatches = 0, near_ties = 0;
  for (int i = 0; i <= 1 << 20; ++i) {
    const float x = float(i) / float(1 << 20);
    const double xd = double(x);
    const double want_srgb = srgb(xd), want_gamma = std::pow(xd, 1 / 2.2), want_drago = exact_drago(xd);
    const float got_srgb = encode_srgb(x);
    worst_srgb = std::max(worst_srgb, std::abs(got_srgb - want_srgb));
    worst_gamma = std::max(worst_gamma, std::abs(encode_gamma(x, float(1 / 2.2)) - want_gamma));
    worst_drago = std::max(worst_drago, std::abs(encode_drago(x, t) - want_drago));
    const double scaled = want_srgb * 255;
    if (std::abs(scaled - std::floor(scaled) - 0.5) < 5e-7 * 255) {
      ++near_ties;
    } else if (quantize_8bit(got_srgb) != int(scaled + 0.5)) {
      ++code_mismatches;
    }
  }
  EXPECT_LT(worst_srgb, 5e-7);
  EXPECT_LT(worst_gamma, 5e-7);
  EXPECT_LT(worst_drago, 5e-7);
  EXPECT_EQ(code_mismatches, 0);
  // A tie window of ±5e-7·255 codes holds ~0.03% of the sweep: nearly every code was compared.
  EXPECT_LT(near_ties, (1 << 20) / 1000);
}

TEST(DisplayEncoding, Quantize8bit) {
  EXPECT_EQ(quantize_8bit(0.0f), 0);
  EXPECT_EQ(quantize_8bit(1.0f), 255);
  EXPECT_EQ(quantize_8bit(0.5f), 128);
  EXPECT_EQ(quantize_8bit(kNaN), 0);
  EXPECT_EQ(quantize_8bit(-3.0f), 0);
  EXPECT_EQ(quantize_8bit(3.0f), 255);
  for (int k = 0; k <= 255; ++k) EXPECT_EQ(quantize_8bit(float(k) / 255.0f), k);
}

}  // namespace
}  // namespace darkroom
