// The contact sheet's pieces (tonemap/contact_sheet.h): the area resampling of its tiles, the
// input's histogram and range, and the sheet's layout.
#include "tonemap/contact_sheet.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/tonemap/test_images.h"

namespace darkroom {
namespace {

TEST(ContactSheet, AreaResamplingKeepsTheMeanAndConstants) {
  const Image hdr = testing::synthetic_hdr(300, 200, -2.0, 3.0);
  for (const auto& [w, h] : {std::pair{120, 80}, std::pair{97, 61}, std::pair{450, 300}}) {
    SCOPED_TRACE(::testing::Message() << w << "x" << h);
    const Image small = resample_area(hdr, w, h);
    ASSERT_EQ(small.width, w);
    ASSERT_EQ(small.height, h);
    for (int c = 0; c < 3; ++c) {
      double in = 0, out = 0;
      for (std::size_t i = 0; i < hdr.pixel_count(); ++i) in += hdr.pixels[3 * i + c];
      for (std::size_t i = 0; i < small.pixel_count(); ++i) out += small.pixels[3 * i + c];
      EXPECT_NEAR(out / small.pixel_count(), in / hdr.pixel_count(), 1e-4 * in / hdr.pixel_count());
    }
  }
  Image grey = Image::rgb(33, 17);
  for (float& v : grey.pixels) v = 0.25f;
  for (float v : resample_area(grey, 10, 7).pixels) EXPECT_NEAR(v, 0.25f, 1e-6f);
  // 2:1 exactly: each output pixel is the mean of its 2 x 2 block.
  const Image half = resample_area(hdr, 150, 100);
  const float mean = (hdr.at(4, 6, 1) + hdr.at(5, 6, 1) + hdr.at(4, 7, 1) + hdr.at(5, 7, 1)) / 4;
  EXPECT_NEAR(half.at(2, 3, 1), mean, 1e-5f * mean);
}

TEST(ContactSheet, DescribesTheInputsLuminance) {
  Image hdr = Image::rgb(64, 32);
  for (int x = 0; x < 64; ++x)
    for (int y = 0; y < 32; ++y) std::fill_n(hdr.pixel(x, y), 3, x == 0 ? 0.0f : float(std::exp2(x / 4.0 - 8)));
  const SheetInput input = describe_input(hdr, "ramp.exr", 32);
  EXPECT_EQ(input.black, 32u);
  std::size_t counted = 0;
  for (std::size_t n : input.histogram) counted += n;
  EXPECT_EQ(counted, hdr.pixel_count() - 32);
  // Luminance of grey is its value: from 2^(1/4 - 8) to 2^(63/4 - 8), 15.5 stops.
  EXPECT_NEAR(input.dynamic_range_stops(), 15.5, 1e-5);
  EXPECT_EQ(input.histogram.size(), 32u);
}

TEST(ContactSheet, LaysOutEveryPanelAndTheHistogram) {
  const Image hdr = testing::synthetic_hdr(200, 100);
  std::vector<SheetPanel> panels;
  for (int i = 0; i < 5; ++i) {
    Image picture = Image::rgb(200, 100);
    for (float& v : picture.pixels) v = 0.1f * float(i + 1);
    panels.push_back({"op" + std::to_string(i), picture, std::nullopt, 0.01 * i});
  }
  const SheetLayout layout;
  const Image sheet = contact_sheet(describe_input(hdr, "x.exr"), panels, layout);
  // Six cells, four to a row: two rows of 480-px tiles (aspect 2:1, 240 px high) and their labels.
  EXPECT_EQ(sheet.width, layout.margin + 4 * (layout.tile_width + layout.margin));
  EXPECT_GT(sheet.height, 2 * 240 + 2 * layout.margin);
  // A tile's centre shows its picture's value; the cell of panel 4 starts the second row.
  auto at = [&](int x, int y) { return sheet.at(x, y, 0); };
  EXPECT_NEAR(at(layout.margin + 240, sheet.height / 4 + 10), 0.1f, 0.02f);
  bool found = false;
  for (int y = 0; y < sheet.height && !found; ++y) found = std::abs(at(layout.margin + 240, y) - 0.5f) < 1e-4f;
  EXPECT_TRUE(found) << "panel 4's picture is not on the sheet";
}

}  // namespace
}  // namespace darkroom
