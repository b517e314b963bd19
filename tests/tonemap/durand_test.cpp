// Durand & Dorsey 2002 (tonemap/durand.h): the operator against the paper's pipeline evaluated
// here in double, and where local operators break.
#include "tonemap/durand.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tests/tonemap/test_images.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/noise_gain.h"

namespace darkroom {
namespace {

// 8-bit sRGB codes of the R, G, B samples (alpha left out), encoded here in double.
std::vector<int> srgb_codes(const Image& display_linear) {
  std::vector<int> codes;
  codes.reserve(display_linear.pixel_count() * 3);
  for (std::size_t i = 0; i < display_linear.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c)
      codes.push_back(testing::srgb_8bit(display_linear.pixels[i * display_linear.channels + c]));
  return codes;
}

double psnr_8bit(const Image& a, const Image& b) {
  const std::vector<int> x = srgb_codes(a), y = srgb_codes(b);
  double se = 0;
  for (std::size_t i = 0; i < x.size(); ++i) se += double(x[i] - y[i]) * (x[i] - y[i]);
  if (se == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / (se / double(x.size())));
}

bool all_finite(const Image& image) {
  return std::all_of(image.pixels.begin(), image.pixels.end(),
                     [](float v) { return std::isfinite(v); });
}

DurandParams exact_params() {
  DurandParams p;
  p.exact = true;
  return p;
}

// The paper's pipeline (sect. 6 and the authors' pseudocode) in double, with a direct bilateral;
// with a floor (log10) above the base's minimum, our dark-noise floor: the compressed range ends
// at the floor and a base below it keeps slope 1.
std::vector<double> reference_durand(const Image& in, double ss, double sr, double contrast,
                                     double floor = -INFINITY) {
  const int w = in.width, h = in.height, r = int(std::ceil(3 * ss));
  const std::size_t n = in.pixel_count();
  std::vector<double> log_i(n), log_f(n);
  for (std::size_t i = 0; i < n; ++i)
    log_i[i] = std::log10(testing::lum_of(&in.pixels[i * 3], 0.27, 0.67, 0.06));
  double fmin = INFINITY, fmax = -INFINITY;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double num = 0, den = 0;
      for (int qy = std::max(0, y - r); qy <= std::min(h - 1, y + r); ++qy)
        for (int qx = std::max(0, x - r); qx <= std::min(w - 1, x + r); ++qx) {
          const double d = log_i[qy * w + qx] - log_i[y * w + x];
          const double k = std::exp(-((qx - x) * (qx - x) + (qy - y) * (qy - y)) / (2 * ss * ss) -
                                    d * d / (2 * sr * sr));
          num += k * log_i[qy * w + qx], den += k;
        }
      log_f[y * w + x] = num / den;
      fmin = std::min(fmin, num / den), fmax = std::max(fmax, num / den);
    }
  const double low = std::max(fmin, floor);
  const double gamma = std::log10(contrast) / (fmax - low);
  std::vector<double> out(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    const double fb = std::max(log_f[i], low);
    const double log_o = gamma * (fb - fmax) + (log_f[i] - fb) + (log_i[i] - log_f[i]);
    const double intensity = std::pow(10.0, log_i[i]);
    for (int c = 0; c < 3; ++c)
      out[i * 3 + c] = in.pixels[i * 3 + c] / intensity * std::pow(10.0, log_o);
  }
  return out;
}

TEST(Durand, ExactPathMatchesThePapersPipelineInDouble) {
  const Image in = testing::synthetic_hdr(31, 19, -4.0, 14.0);
  DurandParams p = DurandParams::paper();  // contrast 5 over the min-max range, nothing of ours
  p.exact = true;
  p.sigma_spatial = 2.0;
  const ToneMapped tm = durand(in, p);
  const std::vector<double> want = reference_durand(in, 2.0, 0.4, 5.0);
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_NEAR(tm.image.pixels[i], want[i], 2e-5 * std::max(1.0, want[i])) << i;
  const double gamma = std::get<double>(tm.parameters.at("durand:gamma"));
  const double range = std::get<double>(tm.parameters.at("durand:baseMax")) -
                       std::get<double>(tm.parameters.at("durand:baseMin"));
  EXPECT_NEAR(gamma * range, std::log10(5.0), 1e-9);
}

// The 99th percentile of the luminance, as numpy's default computes it (type 7), in double.
double luminance_percentile_99(const Image& in) {
  std::vector<double> l;
  for (std::size_t i = 0; i < in.pixel_count(); ++i) l.push_back(testing::lum_of(&in.pixels[i * 3], 0.27, 0.67, 0.06));
  std::sort(l.begin(), l.end());
  const double h = 0.99 * double(l.size() - 1);
  const std::size_t lo = std::size_t(h);
  return l[lo] + (h - double(lo)) * (l[std::min(lo + 1, l.size() - 1)] - l[lo]);
}

// The dark-noise floor (durand.h): on 26 stops, the compressed range ends 12 stops below the 99th
// percentile of the luminance and the base below it keeps the scene's contrast.
TEST(Durand, BaseFloorEndsTheCompressedRangeTwelveStopsBelowTheNinetyNinthPercentile) {
  const Image in = testing::synthetic_hdr(41, 19, -10.0, 26.0);
  DurandParams p = DurandParams::paper();  // the floor on the paper's min-max range
  p.exact = true;
  p.base_floor_stops = 12;
  p.sigma_spatial = 2.0;
  const ToneMapped tm = durand(in, p);
  const double floor = std::log10(luminance_percentile_99(in)) - 12 * std::log10(2.0);
  const std::vector<double> want = reference_durand(in, 2.0, 0.4, 5.0, floor);
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_NEAR(tm.image.pixels[i], want[i], 2e-5 * std::max(1.0, want[i])) << i;
  EXPECT_NEAR(std::get<double>(tm.parameters.at("durand:baseMin")), floor, 1e-6);
  EXPECT_LT(std::get<double>(tm.parameters.at("durand:baseMinMeasured")), floor - 1.0);
  // The paper's range on the same image differs: the floor is doing something here.
  p.base_floor_stops = 0;
  const std::vector<double> paper = reference_durand(in, 2.0, 0.4, 5.0);
  double largest = 0;
  for (std::size_t i = 0; i < want.size(); ++i) largest = std::max(largest, std::abs(want[i] - paper[i]));
  EXPECT_GT(largest, 0.05);
}

// Above 2^20 pixels the percentile comes from a fixed sample of every k-th pixel (durand.cpp):
// on 1.2 Mpx (k = 2) the floor it gives is within 0.01 log10 units (1/30 stop) of the exact one.
TEST(Durand, BaseFloorFromASampleOfALargeImage) {
  const Image in = testing::synthetic_hdr(1500, 800, -10.0, 26.0);
  const double floor = std::log10(luminance_percentile_99(in)) - 12 * std::log10(2.0);
  const ToneMapped tm = durand(in);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("durand:baseMin")), floor, 0.01);
}

// An image whose base lies within the floor's range is mapped exactly as the paper maps it.
TEST(Durand, BaseFloorLeavesAnImageWithinItsRangeBitForBit) {
  const Image in = testing::synthetic_hdr(128, 40, -4.0, 8.0);
  for (bool exact : {false, true}) {
    DurandParams floored, paper;
    floored.exact = paper.exact = exact;
    paper.base_floor_stops = 0;
    EXPECT_EQ(durand(in, floored).image.pixels, durand(in, paper).image.pixels) << exact;
  }
  EXPECT_THROW(durand(in, DurandParams{.base_floor_stops = -1}), std::runtime_error);
  EXPECT_THROW(durand(in, DurandParams{.floor_percentile = 101}), std::runtime_error);
}

TEST(Durand, ReportsEveryParameterAndDefaults) {
  const Image in = testing::synthetic_hdr(200, 50);
  const ToneMapped tm = durand(in);
  const Attributes& a = tm.parameters;
  EXPECT_EQ(std::get<std::string>(a.at("durand:lumWeights")), "reinhard");
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:sigmaSpatial")),
                   4.0);  // 2% of the larger side, for x and y
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:sigmaSpatialFraction")), 0.02);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:sigmaRange")), 0.4);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:contrast")), 20.0);
  EXPECT_EQ(std::get<std::string>(a.at("durand:path")), "grid");
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:gridSpatialCell")),
                   DurandParams{}.grid.spatial_cell);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:gridRangeCell")), DurandParams{}.grid.range_cell);
  EXPECT_EQ(std::get<std::string>(a.at("durand:baseRange")), "percentiles");
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:robustLow")), 1.0);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:robustHigh")), 98.0);
  EXPECT_DOUBLE_EQ(std::get<double>(a.at("durand:noiseSnr")), 10.0);
  const Attributes paper = durand(in, DurandParams::paper()).parameters;
  EXPECT_DOUBLE_EQ(std::get<double>(paper.at("durand:contrast")), 5.0);
  EXPECT_EQ(std::get<std::string>(paper.at("durand:baseRange")), "min-max");
  EXPECT_DOUBLE_EQ(std::get<double>(paper.at("durand:baseFloorStops")), 0.0);
  EXPECT_DOUBLE_EQ(std::get<double>(paper.at("durand:noiseSnr")), 0.0);
  for (const char* key :
       {"durand:baseMin", "durand:baseMax", "durand:gamma", "durand:gridCompensate"})
    EXPECT_TRUE(a.count(key)) << key;
  DurandParams drago_weights;
  drago_weights.weights = kDragoWeights;
  EXPECT_EQ(std::get<std::string>(durand(in, drago_weights).parameters.at("durand:lumWeights")),
            "drago");
  EXPECT_THROW(durand(in, DurandParams{.sigma_range = 0}), std::runtime_error);
  EXPECT_THROW(durand(in, DurandParams{.contrast = 0.5}), std::runtime_error);
}

TEST(Durand, AlphaPassesThroughAndLayoutIsKept) {
  Image in = Image::rgba(20, 10);
  const Image rgb = testing::synthetic_hdr(20, 10);
  for (std::size_t i = 0; i < in.pixel_count(); ++i) {
    for (int c = 0; c < 3; ++c) in.pixels[i * 4 + c] = rgb.pixels[i * 3 + c];
    in.pixels[i * 4 + 3] = float(i % 5) / 4;
  }
  const ToneMapped tm = durand(in);
  ASSERT_EQ(tm.image.channels, 4);
  EXPECT_EQ(tm.image.channel_names, in.channel_names);
  for (std::size_t i = 0; i < in.pixel_count(); ++i)
    EXPECT_EQ(tm.image.pixels[i * 4 + 3], in.pixels[i * 4 + 3]);
}

// The fast path has three schedules (log planes parked in the output, recomputed in place, and
// full planes for the robust range): all must give the result form's pixels, bit for bit.
TEST(Durand, DestinationAndInPlaceFormsMatchTheResultForm) {
  for (bool robust : {false, true}) {
    Image in = testing::synthetic_hdr(83, 47);
    for (int c = 0; c < 3; ++c) in.at(7, 9, c) = 0.0f;  // a black pixel
    DurandParams p;
    p.robust_range = robust;
    const ToneMapped want = durand(in, p);
    Image reused = testing::scaled(in, -3.0f);  // right size, garbage content
    const Attributes a = durand(in, p, reused);
    Image in_place = in;
    durand(in_place, p, in_place);
    EXPECT_EQ(reused.pixels, want.image.pixels) << "robust " << robust;
    EXPECT_EQ(in_place.pixels, want.image.pixels) << "robust " << robust;
    EXPECT_EQ(a, want.parameters);
  }
}

TEST(Durand, FastPathWithin40dBOfExactOnSyntheticImages) {
  for (auto [w, h, low, stops] :
       {std::tuple{160, 96, -8.0, 24.0}, std::tuple{97, 141, -3.0, 12.0}}) {
    const Image in = testing::synthetic_hdr(w, h, low, stops);
    const double db = psnr_8bit(durand(in).image, durand(in, exact_params()).image);
    RecordProperty("psnr_synthetic_" + std::to_string(w), ::testing::PrintToString(db));
    EXPECT_GE(db, 40.0) << w << "x" << h;
  }
}

TEST(Durand, ConstantImageIsNotCompressedAndHasNoNaN) {
  for (bool exact : {false, true}) {
    Image in = testing::rgb_image(9, 7, std::vector<float>(9 * 7 * 3, 0.3f));
    DurandParams p;
    p.exact = exact;
    const ToneMapped tm = durand(in, p);
    EXPECT_EQ(std::get<double>(tm.parameters.at("durand:gamma")), 1.0);  // γ undefined → 1
    for (float v : tm.image.pixels) EXPECT_NEAR(v, 1.0f, 1e-5f);  // the base maps to display white
  }
}

TEST(Durand, TinyImagesWithAHugeSigma) {
  for (bool exact : {false, true}) {
    DurandParams p;
    p.exact = exact;
    EXPECT_TRUE(
        durand(Image::rgb(0, 0), p).image.pixels.empty());  // empty: nothing to do, no error
    const ToneMapped one = durand(testing::rgb_image(1, 1, {2.0f, 4.0f, 1.0f}), p);
    EXPECT_TRUE(all_finite(one.image));
    EXPECT_NEAR(testing::lum_of(one.image.pixels.data(), 0.27, 0.67, 0.06), 1.0,
                1e-5);      // one pixel: white
    p.sigma_spatial = 100;  // σs far larger than the image: the filter is a range-only filter
    const Image three =
        testing::rgb_image(3, 3, {0.01f, 0.01f, 0.01f, 1,    1,   1,   100,  100,  100,  //
                                  0.1f,  0.1f,  0.1f,  10,   10,  10,  0,    0,    0,    //
                                  5,     1,     0.2f,  1000, 900, 800, 0.5f, 0.5f, 0.5f});
    const ToneMapped tm = durand(three, p);
    EXPECT_TRUE(all_finite(tm.image));
    EXPECT_EQ(tm.image.pixels[5 * 3], 0.0f);  // the black pixel stays black
    // Brighter in, brighter out (with σr = 0.4 and values a decade apart each pixel is its own
    // base).
    EXPECT_LT(tm.image.pixels[0], tm.image.pixels[3 * 3]);
    EXPECT_LT(tm.image.pixels[3 * 3], tm.image.pixels[1 * 3]);
    EXPECT_LT(tm.image.pixels[1 * 3], tm.image.pixels[4 * 3]);
  }
}

TEST(Durand, ExtremeRangeStaysFinite) {
  // 1e-10 … 1e10 in one image: a log ramp with noise.
  Image in = Image::rgb(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c)
        in.at(x, y, c) = float(std::pow(10.0, -10.0 + 20.0 * ((x * 48 + y) % 3072) / 3071.0));
  in.at(0, 0, 0) = 1e-10f, in.at(63, 47, 1) = 1e10f;
  for (bool exact : {false, true}) {
    DurandParams p;
    p.exact = exact;
    const ToneMapped tm = durand(in, p);
    EXPECT_TRUE(all_finite(tm.image)) << exact;
    const double range = std::get<double>(tm.parameters.at("durand:baseMax")) -
                         std::get<double>(tm.parameters.at("durand:baseMinMeasured"));
    EXPECT_GT(range, 10.0);
    p.base_floor_stops = 0;  // and the paper's range over all 20 decades
    EXPECT_TRUE(all_finite(durand(in, p).image)) << exact;
  }
}

TEST(Durand, BadPixelsAfterThePolicyGiveFiniteOutput) {
  const float inf = std::numeric_limits<float>::infinity(),
              nan = std::numeric_limits<float>::quiet_NaN();
  for (BadPixelPolicy policy :
       {BadPixelPolicy::clamp, BadPixelPolicy::zero, BadPixelPolicy::keep_negative}) {
    Image in = testing::synthetic_hdr(40, 30);
    in.at(3, 3, 0) = nan, in.at(10, 5, 1) = inf, in.at(20, 7, 2) = -inf, in.at(30, 9, 0) = -5.0f;
    for (int c = 0; c < 3; ++c) in.at(5, 20, c) = 0.0f, in.at(6, 21, c) = -1.0f;
    fix_bad_pixels(in, policy);
    for (bool exact : {false, true}) {
      DurandParams p;
      p.exact = exact;
      const ToneMapped tm = durand(in, p);
      EXPECT_TRUE(all_finite(tm.image)) << to_string(policy) << " exact " << exact;
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(tm.image.at(5, 20, c), 0.0f);  // black stays black
        EXPECT_EQ(tm.image.at(6, 21, c), 0.0f);  // negative (kept or zeroed): I <= 0 → black
      }
    }
  }
  // An all-black image: nothing to filter, black out, no NaN.
  const ToneMapped black = durand(Image::rgb(8, 8));
  for (float v : black.image.pixels) EXPECT_EQ(v, 0.0f);
}

TEST(Durand, RobustRangeIgnoresAHotPixel) {
  Image in = testing::synthetic_hdr(128, 64, -2.0, 10.0);
  const DurandParams paper = DurandParams::paper();
  const double plain = std::get<double>(durand(in, paper).parameters.at("durand:gamma"));
  for (int c = 0; c < 3; ++c) in.at(100, 30, c) = 1e9f;  // one hot pixel, 6 decades above the rest
  DurandParams robust = paper;
  robust.robust_range = true;
  const ToneMapped tm = durand(in, robust);
  EXPECT_NEAR(std::get<double>(tm.parameters.at("durand:gamma")), plain, 0.05 * plain);
  EXPECT_LT(std::get<double>(durand(in, paper).parameters.at("durand:gamma")),
            0.6 * plain);  // min/max is pulled
  EXPECT_EQ(std::get<double>(tm.parameters.at("durand:robustHigh")), 99.5);
}

// Halo measure: a grey step edge of ratio `ratio` in the middle of a 256 × 32 image (σs = 5.12 px).
// On each side, the reference level is the median display-linear luminance of the middle row
// farther than 5σs from the edge; the overshoot is the largest |L − reference| / reference over
// the pixels of that side within 5σs of the edge, the larger of the two sides.
double step_overshoot(double ratio, const DurandParams& p) {
  const int w = 256, h = 32, edge = 128;
  Image in = Image::rgb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) in.at(x, y, c) = x < edge ? 1.0f : float(ratio);
  const ToneMapped tm = durand(in, p);
  const double reach = 5 * std::get<double>(tm.parameters.at("durand:sigmaSpatial"));
  double worst = 0;
  for (int side : {0, 1}) {
    std::vector<double> far, near;
    for (int x = side ? edge : 0; x < (side ? w : edge); ++x) {
      const double l = testing::lum_of(tm.image.pixel(x, h / 2), 0.27, 0.67, 0.06);
      const double distance = side ? x - edge + 0.5 : edge - 0.5 - x;
      (distance > reach ? far : near).push_back(l);
    }
    std::nth_element(far.begin(), far.begin() + far.size() / 2, far.end());
    const double ref = far[far.size() / 2];
    for (double l : near) worst = std::max(worst, std::abs(l - ref) / ref);
  }
  return worst;
}

TEST(DurandStability, NoHaloAtAThousandToOneStep) {
  for (bool exact : {false, true}) {
    DurandParams p;
    p.exact = exact;
    const double overshoot = step_overshoot(1000.0, p);
    RecordProperty(exact ? "halo_1000_exact" : "halo_1000_grid",
                   ::testing::PrintToString(overshoot));
    // A 3-decade step is 7.5 σr: the range weight across it is e^-28, so the base follows the
    // step and no halo forms; what remains is float rounding.
    EXPECT_LT(overshoot, 1e-3) << (exact ? "exact" : "grid");
  }
  // A step of 1:3 (0.48 decades = 1.2 σr) is where the range kernel lets the two sides mix: the
  // base blurs across the edge, the detail layer keeps the difference and the compressed output
  // over/undershoots by ~16% (measured: 0.158 grid, 0.163 exact). Documented and bounded.
  for (bool exact : {false, true}) {
    DurandParams p;
    p.exact = exact;
    const double small = step_overshoot(3.0, p);
    RecordProperty(exact ? "halo_3_exact" : "halo_3_grid", ::testing::PrintToString(small));
    EXPECT_LT(small, 0.2) << (exact ? "exact" : "grid");
  }
}

// Noise (the probe and the figure are tonemap/noise_gain.h's): the detail layer
// keeps the input's relative noise, so the operator passes it on nearly unchanged (gain ~1); the
// base, averaged over ~(2σs)² pixels, adds almost none.
TEST(DurandStability, NoiseGainIsBounded) {
  for (bool exact : {false, true}) {
    DurandParams p;
    p.exact = exact;
    const NoiseGain g = measure_noise_gain([&](const Image& i) { return durand(i, p); });
    RecordProperty(exact ? "noise_gain_exact" : "noise_gain_grid",
                   ::testing::PrintToString(g.gain));
    EXPECT_GT(g.pixels, 1000u);
    EXPECT_LT(g.gain, 1.1) << (exact ? "exact" : "grid");
    EXPECT_GT(g.gain, 0.8) << (exact ? "exact" : "grid");
  }
}

}  // namespace
}  // namespace darkroom
