// Durand's fast path (bilateral grid, default settings) against the exact path on the shared
// photographs: PSNR of the final 8-bit sRGB output >= 40 dB.
//
// How we crop: the exact path costs (6σs)² operations per pixel, too slow for whole images, so
// the operator runs on a crop of the photograph *with σs fixed to 2% of the full image's larger
// side* (DurandParams::sigma_spatial), both paths on the same crop (same borders, same base range).
// Two crops per image: the centre, and one centred on the brightest pixel (a lamp, the sun: where
// the range kernel matters most). The default (unit) binary checks a few photographs on 128²
// crops; the slow binary (DARKROOM_DURAND_ALL_PHOTOS) every photograph on 256² crops.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/image_io.h"
#include "tests/support/test_support.h"
#include "tests/tonemap/test_images.h"
#include "tonemap/batch.h"
#include "tonemap/durand.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;

double psnr_8bit(const Image& a, const Image& b, int* worst) {
  double se = 0;
  *worst = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    const int d = testing::srgb_8bit(a.pixels[i]) - testing::srgb_8bit(b.pixels[i]);
    se += double(d) * d;
    *worst = std::max(*worst, std::abs(d));
  }
  if (se == 0) return std::numeric_limits<double>::infinity();
  return 10 * std::log10(255.0 * 255.0 / (se / double(a.pixels.size())));
}

std::vector<std::string> photographs(const fs::path& dir) {
#ifdef DARKROOM_DURAND_ALL_PHOTOS
  return darkroom::testing::manifest_file_names(dir);
#else
  return {"oei_Desk.exr", "ph_moonless_golf_1k.hdr", "oei_GoldenGate.exr", "exr_comp_none.exr"};
#endif
}

// Distinct suite names: ctest names tests by suite.test, across binaries.
#ifdef DARKROOM_DURAND_ALL_PHOTOS
constexpr int kCrop = 256;
#define DURAND_PHOTO_SUITE DurandOnAllSharedPhotos
#else
constexpr int kCrop = 128;
#define DURAND_PHOTO_SUITE DurandOnSharedPhotos
#endif

TEST(DURAND_PHOTO_SUITE, FastPathWithin40dBOfExact) {
  DARKROOM_REQUIRE_SHARED(hdr, "hdr");
  double lowest = std::numeric_limits<double>::infinity();
  for (const std::string& name : photographs(hdr)) {
    SCOPED_TRACE(name);
    const Image full = operator_input_rgb(read_image((hdr / name).string()));
    DurandParams fast;
    fast.sigma_spatial = durand_sigma_spatial(fast, full.width, full.height);
    DurandParams exact = fast;
    exact.exact = true;
    const int w = std::min(kCrop, full.width), h = std::min(kCrop, full.height);
    // The brightest pixel by plain luminance.
    std::size_t brightest = 0;
    double best = -1;
    for (std::size_t i = 0; i < full.pixel_count(); ++i) {
      const double l = testing::lum_of(&full.pixels[i * 3], 0.27, 0.67, 0.06);
      if (l > best) best = l, brightest = i;
    }
    const int bx = int(brightest % full.width), by = int(brightest / full.width);
    const std::pair<int, int> origins[2] = {
        {(full.width - w) / 2, (full.height - h) / 2},
        {std::clamp(bx - w / 2, 0, full.width - w), std::clamp(by - h / 2, 0, full.height - h)}};
    for (const auto& [x0, y0] : origins) {
      const Image part = crop(full, Window{x0, y0, w, h});
      int worst = 0;
      const double db = psnr_8bit(durand(part, fast).image, durand(part, exact).image, &worst);
      std::printf(
          "[ durand  ] %-26s sigma_s %6.2f px  crop %dx%d at (%d,%d)  PSNR %6.2f dB  max |d| %d "
          "codes\n",
          name.c_str(), fast.sigma_spatial, w, h, x0, y0, db, worst);
      EXPECT_GE(db, 40.0) << "crop at (" << x0 << ", " << y0 << ")";
      lowest = std::min(lowest, db);
    }
  }
  RecordProperty("lowest_psnr_db", ::testing::PrintToString(lowest));
}

}  // namespace
}  // namespace darkroom
