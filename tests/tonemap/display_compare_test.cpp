// compare_display: the 8-bit differences and SSIM the radiance experiment reports.
#include <gtest/gtest.h>

#include <random>

#include "common/error.h"
#include "tonemap/display_compare.h"

namespace darkroom {
namespace {

Image gradient_image(int width, int height) {
  Image image = Image::rgb(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float* p = image.pixel(x, y);
      p[0] = float(x) / float(width - 1);
      p[1] = float(y) / float(height - 1);
      p[2] = 0.5f + 0.4f * std::sin(0.3f * float(x + y));
    }
  return image;
}

TEST(DisplayCompare, IdenticalImagesDifferByNothing) {
  const Image a = gradient_image(40, 30);
  const DisplayDifference d = compare_display(a, a);
  EXPECT_EQ(d.mean_codes, 0);
  EXPECT_EQ(d.max_codes, 0);
  EXPECT_NEAR(d.ssim, 1, 1e-9);
}

TEST(DisplayCompare, CodesCountedAfterQuantisationAndSymmetric) {
  const Image a = gradient_image(40, 30);
  Image b = a;
  for (std::size_t i = 0; i < b.pixels.size(); i += 3) b.pixels[i] += 10.0f / 255;  // red +10 codes
  const DisplayDifference d = compare_display(a, b);
  // Red moves 10 codes except where it clips at 255; green and blue do not move.
  EXPECT_EQ(d.max_codes, 10);
  EXPECT_GT(d.mean_codes, 10.0 / 3 * 0.8);
  EXPECT_LE(d.mean_codes, 10.0 / 3 + 1e-9);
  // A shift keeps the structure: SSIM stays high but below 1 (its luminance term).
  EXPECT_LT(d.ssim, 1);
  EXPECT_GT(d.ssim, 0.9);
  const DisplayDifference back = compare_display(b, a);
  EXPECT_EQ(back.max_codes, d.max_codes);
  EXPECT_DOUBLE_EQ(back.mean_codes, d.mean_codes);
  EXPECT_NEAR(back.ssim, d.ssim, 1e-12);
  // Sub-code differences vanish, as they would in a PNG.
  Image c = a;
  for (float& v : c.pixels) v += 0.2f / 255;
  EXPECT_LE(compare_display(a, c).max_codes, 1);
}

TEST(DisplayCompare, NoiseAndInversionLowerSsimInOrder) {
  const Image a = gradient_image(64, 48);
  std::mt19937 random(3);
  std::normal_distribution<float> noise(0, 0.05f);
  Image noisy = a, very_noisy = a, inverted = a;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    noisy.pixels[i] += noise(random);
    very_noisy.pixels[i] += 4 * noise(random);
    inverted.pixels[i] = 1 - a.pixels[i];
  }
  const double s1 = compare_display(a, noisy).ssim, s2 = compare_display(a, very_noisy).ssim;
  const double s3 = compare_display(a, inverted).ssim;
  EXPECT_LT(s1, 0.99);
  EXPECT_LT(s2, s1);
  EXPECT_LT(s3, 0.1);  // anti-correlated structure
  EXPECT_GE(s3, -1);
}

TEST(DisplayCompare, SizesMustMatch) {
  EXPECT_THROW(compare_display(gradient_image(8, 8), gradient_image(8, 9)), UserError);
  Image grey(8, 8, {"Y"});
  EXPECT_THROW(compare_display(grey, grey), UserError);
}

}  // namespace
}  // namespace darkroom
