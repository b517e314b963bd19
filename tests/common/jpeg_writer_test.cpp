// The JPEG writer (common/jpeg_writer.cpp, libjpeg-turbo) read back through OpenImageIO: the size,
// the same pixels as OpenImageIO's own JPEG writer gives at the same quality (the writer it
// replaced), closer to the input at a higher quality, alpha dropped, the description and
// attributes in a COM marker, and one-line errors when the file cannot be written.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/image_codecs.h"
#include "common/image_io.h"
#include "tests/common/io_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;
using testing::TempDirTest;
using JpegWriterTest = TempDirTest;

// Smooth colour ramps with a little texture; odd sizes, so that the last MCU row and column are
// partial (4:2:0 MCUs are 16x16).
Image picture(int width, int height, bool alpha) {
  Image image = alpha ? Image::rgba(width, height) : Image::rgb(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      image.at(x, y, 0) = float(x) / float(width - 1);
      image.at(x, y, 1) = float(y) / float(height - 1);
      image.at(x, y, 2) = 0.5f + 0.25f * std::sin(0.3f * float(x + y));
      if (alpha) image.at(x, y, 3) = 0.5f;
    }
  return image;
}

// Mean and largest |difference| of R, G, B in 8-bit code values.
std::pair<double, double> code_error(const Image& a, const Image& b) {
  double sum = 0, largest = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = std::abs(double(a.at(x, y, c)) - double(b.at(x, y, c))) * 255;
        sum += d;
        largest = std::max(largest, d);
      }
  return {sum / (3.0 * a.width * a.height), largest};
}

// The image's R, G, B written by OpenImageIO's JPEG writer at `quality`.
void write_with_oiio(const std::string& file, const Image& image, int quality) {
  std::vector<float> rgb;
  for (std::size_t p = 0; p < image.pixel_count(); ++p)
    for (int c = 0; c < 3; ++c) rgb.push_back(image.pixels[p * image.channels + std::size_t(c)]);
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("compression", fmt::format("jpeg:{}", quality));
  auto out = OIIO::ImageOutput::create(file);
  ASSERT_TRUE(out && out->open(file, spec) && out->write_image(OIIO::TypeFloat, rgb.data()) &&
              out->close());
}

TEST_F(JpegWriterTest, SamePixelsAsOpenImageIOsWriterAndCloserAtHigherQuality) {
  const Image image = picture(101, 67, /*alpha=*/true);
  WriteOptions options;  // quality 95, the default
  write_image(path("q95.jpg"), image, options);
  options.jpeg_quality = 40;
  write_image(path("q40.jpg"), image, options);
  write_with_oiio(path("oiio95.jpg"), image, 95);
  write_with_oiio(path("oiio40.jpg"), image, 40);
  const Image good = read_image(path("q95.jpg"));  // through OpenImageIO
  const Image poor = read_image(path("q40.jpg"));
  ASSERT_EQ(good.width, 101);
  ASSERT_EQ(good.height, 67);
  EXPECT_EQ(good.channels, 3);  // JPEG holds no alpha
  EXPECT_EQ(good.pixels, read_image(path("oiio95.jpg")).pixels);
  EXPECT_EQ(poor.pixels, read_image(path("oiio40.jpg")).pixels);
  EXPECT_LT(code_error(good, image).first, code_error(poor, image).first);
  EXPECT_GT(fs::file_size(path("q95.jpg")), fs::file_size(path("q40.jpg")));
}

TEST_F(JpegWriterTest, DescriptionAndAttributesGoIntoACommentMarker) {
  Image image = picture(16, 16, false);
  image.attributes["ImageDescription"] = std::string("a test sky");
  image.attributes["darkroom:op"] = std::string("drago");
  image.attributes["darkroom:bias"] = 0.85f;
  image.attributes["oiio:ColorSpace"] = std::string("sRGB");  // an encoding attribute: left out
  write_image(path("meta.jpg"), image);
  const std::string bytes = testing::read_bytes(path("meta.jpg"));
  EXPECT_NE(bytes.find("\xff\xfe"), std::string::npos);  // the COM marker
  const Image back = read_image(path("meta.jpg"));
  const std::string description = std::get<std::string>(back.attributes.at("ImageDescription"));
  EXPECT_EQ(description, "a test sky\ndarkroom:bias=0.85\ndarkroom:op=drago");
}

TEST_F(JpegWriterTest, UnwritableFilesGiveOneLineErrors) {
  const Image image = picture(40, 30, false);
  // The temporary file's folder is missing: fopen fails.
  testing::expect_user_error(
      [&] { write_jpeg(path("missing/.t.jpg"), path("missing/t.jpg"), image, WriteOptions{}); },
      path("missing/t.jpg"), "No such file");
  // A full disk: libjpeg's own write error, through its error_exit.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  testing::expect_user_error(
      [&] { write_jpeg("/dev/full", "full.jpg", picture(400, 300, false), WriteOptions{}); },
      "full.jpg");
}

}  // namespace
}  // namespace darkroom
