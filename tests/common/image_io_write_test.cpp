// write_image: EXR round trips (values, windows, typed attributes), PNG/TIFF/JPEG encoding and
// metadata, the alpha convention, and the temporary-file-and-rename behaviour.
#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include "common/image_io.h"
#include "tests/common/io_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;
using testing::TempDirTest;
class WriteTest : public TempDirTest {
 protected:
  std::vector<std::string> files() const {
    std::vector<std::string> names;
    for (const auto& f : fs::directory_iterator(dir()))
      names.push_back(f.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
};

// Values no narrower format would keep: negatives, subnormal-ish, huge, non-dyadic.
Image awkward_rgba() {
  Image image = Image::rgba(5, 3);
  const float values[] = {0.1f, -2.5f, 1e-30f, 3.4e38f, 65504.5f, 1.0f / 3.0f, 7e-8f, 12345.678f};
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = values[i % 8] * float(1 + i);
  return image;
}

TEST_F(WriteTest, ExrFloatRoundTripKeepsValuesWindowsAndTypedAttributes) {
  Image image = awkward_rgba();
  image.data_window = {3, 4, 5, 3};
  image.display_window = {0, 0, 20, 10};
  image.attributes["darkroom:samples"] = 64;
  image.attributes["darkroom:key"] = 0.18f;
  image.attributes["darkroom:renderSeconds"] = 1234.5678901234;
  image.attributes["darkroom:op"] = std::string("reinhard");
  const std::string file = path("round.exr");
  write_image(file, image);
  const Image back = read_image(file);
  EXPECT_EQ(back.channel_names, image.channel_names);
  EXPECT_EQ(back.pixels, image.pixels);  // bit-exact floats
  EXPECT_EQ(back.data_window, image.data_window);
  EXPECT_EQ(back.display_window, image.display_window);
  ASSERT_TRUE(back.attributes.count("darkroom:samples"));
  EXPECT_EQ(std::get<int>(back.attributes.at("darkroom:samples")), 64);
  EXPECT_EQ(std::get<float>(back.attributes.at("darkroom:key")), 0.18f);
  EXPECT_EQ(std::get<double>(back.attributes.at("darkroom:renderSeconds")), 1234.5678901234);
  EXPECT_EQ(std::get<std::string>(back.attributes.at("darkroom:op")), "reinhard");
}

TEST_F(WriteTest, ExrHalfRoundTripWithinHalfPrecision) {
  Image image = testing::ramp_image(6, 4, {"R", "G", "B"}, 0.0137f);
  image.at(0, 0, 0) = 1e5f;  // beyond half's range
  WriteOptions half;
  half.exr_pixel_type = ExrPixelType::Half;
  const std::string file = path("half.exr");
  write_image(file, image, half);
  const Image back = read_image(file);
  ASSERT_EQ(back.pixels.size(), image.pixels.size());
  EXPECT_TRUE(std::isinf(back.at(0, 0, 0)));
  for (std::size_t i = 1; i < image.pixels.size(); ++i) {
    EXPECT_EQ(back.pixels[i], float(Imath::half(image.pixels[i]))) << i;  // rounded to nearest
    EXPECT_NEAR(back.pixels[i], image.pixels[i], std::abs(image.pixels[i]) / 2048 + 6e-8f) << i;
  }
}

TEST_F(WriteTest, EveryExrCompressionWritesAndLosslessOnesAreExact) {
  const Image image = testing::ramp_image(37, 21, {"R", "G", "B"}, 0.25f);
  for (const char* comp :
       {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab", "dwaa:45"}) {
    SCOPED_TRACE(comp);
    WriteOptions options;
    options.exr_compression = comp;
    options.exr_pixel_type = ExrPixelType::Half;
    const std::string file = path(std::string("c_") + comp + ".exr");
    ASSERT_NO_THROW(write_image(file, image, options));
    const Image back = read_image(file);
    const std::string name(comp);
    ASSERT_EQ(back.pixels.size(), image.pixels.size());
    if (name == "none" || name == "rle" || name == "zips" || name == "zip" || name == "piz" ||
        name == "pxr24") {  // pxr24 is lossless for half
      for (std::size_t i = 0; i < image.pixels.size(); ++i)
        ASSERT_EQ(back.pixels[i], float(Imath::half(image.pixels[i]))) << i;
    }
  }
  WriteOptions bad;
  bad.exr_compression = "lzw";
  testing::expect_user_error([&] { write_image(path("bad.exr"), image, bad); }, path("bad.exr"),
                             "lzw");
  bad.exr_compression = "piz:3";
  testing::expect_user_error([&] { write_image(path("bad.exr"), image, bad); }, path("bad.exr"));
  EXPECT_FALSE(fs::exists(path("bad.exr")));
}

TEST_F(WriteTest, Png8And16BitValuesAndTextMetadata) {
  for (int bits : {8, 16}) {
    SCOPED_TRACE(bits);
    const float top = bits == 8 ? 255.0f : 65535.0f;
    Image image = Image::rgb(4, 2);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      image.pixels[i] = float(i * 37 % 256) / 255.0f;
    image.at(0, 0, 0) = 1.7f;          // clamped to 1
    image.at(1, 0, 0) = -0.3f;         // clamped to 0
    image.at(2, 0, 0) = 100.4f / top;  // rounds to 100
    image.at(3, 0, 0) = 100.6f / top;  // rounds to 101
    image.at(0, 1, 1) = std::numeric_limits<float>::quiet_NaN();  // written as 0
    image.attributes["darkroom:op"] = std::string("drago");
    image.attributes["darkroom:bias"] = 0.85f;
    image.attributes["darkroom:samples"] = 7;
    image.attributes["darkroom:ldmax"] = 100.25;
    WriteOptions options;
    options.bits = bits;
    const std::string file = path(fmt::format("out{}.png", bits));
    write_image(file, image, options);

    auto in = OIIO::ImageInput::open(file);
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().format, bits == 8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16);
    in.reset();
    const Image back = read_image(file);
    EXPECT_EQ(back.at(0, 0, 0), 1.0f);
    EXPECT_EQ(back.at(1, 0, 0), 0.0f);
    EXPECT_FLOAT_EQ(back.at(2, 0, 0) * top, 100.0f);
    EXPECT_FLOAT_EQ(back.at(3, 0, 0) * top, 101.0f);
    EXPECT_EQ(back.at(0, 1, 1), 0.0f);
    for (std::size_t i = 1; i < image.pixels.size(); ++i)
      if (i != 3 && i != 6 && i != 9 && i != 13) {
        EXPECT_NEAR(back.pixels[i], image.pixels[i], 0.5f / top + 1e-7f) << i;
      }
    auto text = [&](const char* name) {
      auto it = back.attributes.find(name);
      return it == back.attributes.end() ? std::string("(missing)")
                                         : std::get<std::string>(it->second);
    };
    EXPECT_EQ(text("darkroom:op"), "drago");
    EXPECT_EQ(text("darkroom:bias"), "0.85");
    EXPECT_EQ(text("darkroom:samples"), "7");
    EXPECT_EQ(text("darkroom:ldmax"), "100.25");
    // Independently of OIIO's reader: a PNG tEXt chunk is "tEXt" keyword NUL text.
    const std::string bytes = testing::read_bytes(file);
    using namespace std::string_literals;
    EXPECT_NE(bytes.find("tEXtdarkroom:op\0drago"s), std::string::npos);
    EXPECT_NE(bytes.find("tEXtdarkroom:samples\0"
                         "7"s),
              std::string::npos);
  }
}

// --png-level reaches zlib: level 0 stores the rows (larger file), every level decodes to the same
// codes, and a level outside 0..9 is a user error naming the file.
TEST_F(WriteTest, PngCompressionLevel) {
  Image image = Image::rgb(64, 64);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i % 97) / 96.0f;
  WriteOptions stored, smallest, bad;
  stored.png_level = 0;
  smallest.png_level = 9;
  bad.png_level = 10;
  write_image(path("stored.png"), image, stored);
  write_image(path("smallest.png"), image, smallest);
  EXPECT_GT(fs::file_size(path("stored.png")), 64u * 64u * 3u);
  EXPECT_LT(fs::file_size(path("smallest.png")), fs::file_size(path("stored.png")) / 2);
  EXPECT_EQ(read_image(path("stored.png")).pixels, read_image(path("smallest.png")).pixels);
  testing::expect_user_error([&] { write_image(path("bad.png"), image, bad); }, path("bad.png"));
  EXPECT_FALSE(fs::exists(path("bad.png")));
}

// The filter type byte of each row of an 8-bit PNG (PNG spec. sect. 9: 0 none, 1 sub, 2 up,
// 3 average, 4 Paeth), from its IDAT stream inflated by zlib.
std::vector<int> png_row_filters(const std::string& file, int width, int height, int channels) {
  const std::size_t row = 1 + std::size_t(width) * channels;
  const std::string raw = testing::png_filtered_rows(file, row * height);
  std::vector<int> filters;
  for (int y = 0; y < height; ++y) filters.push_back(std::uint8_t(raw[std::size_t(y) * row]));
  return filters;
}

// --png-filter reaches libpng: every row carries the chosen filter, adaptive mixes them on an
// image where different rows favour different filters, all decode to the same codes, and an
// unknown name is a user error naming the file.
TEST_F(WriteTest, PngRowFilter) {
  const int w = 96, h = 48;
  Image image = Image::rgb(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)  // flat bands, horizontal and vertical ramps, noise
        image.at(x, y, c) = y < 12 ? 0.5f : y < 24 ? float(x) / w : y < 36 ? float(y) / h : float((x * 37 + y * 91 + c * 13) % 101) / 100.0f;
  const std::vector<std::pair<std::string, int>> fixed = {{"none", 0}, {"sub", 1}, {"up", 2}, {"avg", 3}, {"paeth", 4}};
  PlaneVector<float> decoded;
  for (const auto& [name, type] : fixed) {
    SCOPED_TRACE(name);
    WriteOptions options;
    options.png_filter = name;
    write_image(path(name + ".png"), image, options);
    for (int t : png_row_filters(path(name + ".png"), w, h, 3)) EXPECT_EQ(t, type);
    const Image back = read_image(path(name + ".png"));
    if (decoded.empty()) decoded = back.pixels;
    EXPECT_EQ(back.pixels, decoded);
  }
  WriteOptions adaptive, defaults, bad;
  adaptive.png_filter = "adaptive";
  write_image(path("adaptive.png"), image, adaptive);
  const std::vector<int> mixed = png_row_filters(path("adaptive.png"), w, h, 3);
  EXPECT_GT(std::set<int>(mixed.begin(), mixed.end()).size(), 1u);
  EXPECT_EQ(read_image(path("adaptive.png")).pixels, decoded);
  write_image(path("default.png"), image, defaults);  // sampled: avg or paeth, the same codes
  for (int t : png_row_filters(path("default.png"), w, h, 3)) EXPECT_TRUE(t == 3 || t == 4) << t;
  EXPECT_EQ(read_image(path("default.png")).pixels, decoded);
  bad.png_filter = "best";
  testing::expect_user_error([&] { write_image(path("bad.png"), image, bad); }, path("bad.png"));
  EXPECT_FALSE(fs::exists(path("bad.png")));
}

// --png-strategy reaches the writer: every strategy decodes to the same codes, an unknown one is
// a user error naming the file.
TEST_F(WriteTest, PngStrategy) {
  Image image = Image::rgb(64, 64);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i * 31 % 97) / 96.0f;
  WriteOptions defaults, bad;
  write_image(path("default.png"), image, defaults);
  const PlaneVector<float> decoded = read_image(path("default.png")).pixels;
  for (const char* strategy : {"sampled", "rle", "filtered"}) {
    WriteOptions options;
    options.png_strategy = strategy;
    write_image(path("s.png"), image, options);
    EXPECT_EQ(read_image(path("s.png")).pixels, decoded) << strategy;
  }
  bad.png_strategy = "fastest";
  testing::expect_user_error([&] { write_image(path("bad.png"), image, bad); }, path("bad.png"));
  EXPECT_FALSE(fs::exists(path("bad.png")));
}

// Integer formats take straight colour and store it unchanged, with the alpha channel.
TEST_F(WriteTest, PngAndTiffStoreStraightColourWithAlpha) {
  Image image = Image::rgba(2, 1);
  const float px[8] = {0.8f, 0.4f, 0.2f, 0.5f, 1.0f, 1.0f, 1.0f, 0.0f};
  std::copy(px, px + 8, image.pixels.begin());
  for (const char* name : {"a.png", "a.tif"}) {
    SCOPED_TRACE(name);
    const std::string file = path(name);
    write_image(file, image);
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // give us the stored (straight) values
    auto in = OIIO::ImageInput::open(file, &config);
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().nchannels, 4);
    std::vector<float> stored(8);
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeFloat, stored.data()));
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(stored[i], px[i], 0.5f / 255 + 1e-6f) << i;
    // read_image gives associated colour, Darkroom's convention.
    const Image back = read_image(file);
    ASSERT_TRUE(back.has_alpha());
    EXPECT_NEAR(back.at(0, 0, 0), 0.8f * 0.5f, 1.0f / 255);
    EXPECT_NEAR(back.at(1, 0, 0), 0.0f, 1e-6f);
  }
}

// The display encoding tag lands in the PNG as an sRGB or gAMA chunk.
TEST_F(WriteTest, ColourSpaceTagsPng) {
  const Image image = testing::ramp_image(2, 2, {"R", "G", "B"}, 0.1f);
  WriteOptions options;
  write_image(path("plain.png"), image, options);
  options.colour_space = "sRGB";
  write_image(path("srgb.png"), image, options);
  options.colour_space = "GammaCorrected2.2";
  write_image(path("gamma.png"), image, options);
  const std::string plain = testing::read_bytes(path("plain.png"));
  EXPECT_EQ(plain.find("sRGB"), std::string::npos);
  EXPECT_EQ(plain.find("gAMA"), std::string::npos);
  EXPECT_NE(testing::read_bytes(path("srgb.png")).find("sRGB"), std::string::npos);
  EXPECT_NE(testing::read_bytes(path("gamma.png")).find("gAMA"), std::string::npos);
  options.colour_space = "rec709ish";
  testing::expect_user_error([&] { write_image(path("bad.png"), image, options); }, path("bad.png"),
                             "rec709ish");
}

TEST_F(WriteTest, Tiff16AndJpegCarryAttributesInImageDescription) {
  Image image = testing::ramp_image(16, 16, {"R", "G", "B"}, 1.0f / 2000);
  image.attributes["darkroom:op"] = std::string("reinhard");
  image.attributes["darkroom:key"] = 0.18f;
  WriteOptions options;
  options.bits = 16;
  write_image(path("t.tif"), image, options);
  const Image tiff = read_image(path("t.tif"));
  EXPECT_NEAR(tiff.at(5, 3, 1), image.at(5, 3, 1), 0.5f / 65535 + 1e-7f);
  const std::string description = std::get<std::string>(tiff.attributes.at("ImageDescription"));
  EXPECT_NE(description.find("darkroom:op=reinhard"), std::string::npos) << description;
  EXPECT_NE(description.find("darkroom:key=0.18"), std::string::npos) << description;

  options.jpeg_quality = 95;
  write_image(path("good.jpg"), image, options);
  options.jpeg_quality = 5;
  write_image(path("poor.jpg"), image, options);
  EXPECT_GT(fs::file_size(path("good.jpg")), fs::file_size(path("poor.jpg")));
  const Image jpeg = read_image(path("good.jpg"));
  EXPECT_NEAR(jpeg.at(8, 8, 0), image.at(8, 8, 0), 0.03f);
  EXPECT_NE(
      std::get<std::string>(jpeg.attributes.at("ImageDescription")).find("darkroom:op=reinhard"),
      std::string::npos);
  options.jpeg_quality = 0;
  testing::expect_user_error([&] { write_image(path("q.jpg"), image, options); }, path("q.jpg"),
                             "quality");
}

TEST_F(WriteTest, AtomicWriteLeavesOnlyTheTarget) {
  const Image image = testing::ramp_image(3, 3, {"R", "G", "B"}, 0.1f);
  for (const char* name : {"a.exr", "b.png", "c.tif", "d.jpg", "e.hdr", "f.pfm"})
    write_image(path(name), image);
  EXPECT_EQ(files(),
            (std::vector<std::string>{"a.exr", "b.png", "c.tif", "d.jpg", "e.hdr", "f.pfm"}));
  write_image(path("a.exr"), image);  // replacing an existing file
  EXPECT_EQ(files().size(), 6u);
}

TEST_F(WriteTest, FailedWriteKeepsTheExistingFileAndLeavesNoTemporary) {
  const std::string target = path("keep.png");
  testing::write_bytes(target, "precious");
  Image no_red(2, 2, {"X", "G", "B"});  // fails after the temporary file exists
  testing::expect_user_error([&] { write_image(target, no_red); }, target, "R");
  EXPECT_EQ(testing::read_bytes(target), "precious");
  EXPECT_EQ(files(), std::vector<std::string>{"keep.png"});
  testing::expect_user_error([&] { write_image(path("x.bmp"), no_red); }, path("x.bmp"),
                             "unknown format");
  WriteOptions bits;
  bits.bits = 12;
  testing::expect_user_error(
      [&] {
        write_image(target, testing::ramp_image(2, 2, {"R", "G", "B"}), bits);
      },
      target, "12 bits");
  EXPECT_EQ(testing::read_bytes(target), "precious");
  EXPECT_EQ(files(), std::vector<std::string>{"keep.png"});
}

TEST_F(WriteTest, UnwritablePathsAreOneLineUserErrors) {
  const Image image = testing::ramp_image(2, 2, {"R", "G", "B"});
  const std::string missing = path("no/such/folder/out.png");
  testing::expect_user_error([&] { write_image(missing, image); }, missing, "does not exist");
  testing::write_bytes(path("plain"), "x");
  const std::string under_file = path("plain/out.png");
  testing::expect_user_error([&] { write_image(under_file, image); }, under_file);
  fs::create_directory(path("taken.png"));
  testing::expect_user_error([&] { write_image(path("taken.png"), image); }, path("taken.png"),
                             "directory");
  testing::expect_user_error([&] { write_image(path("empty.png"), Image()); }, path("empty.png"),
                             "empty");
}

TEST_F(WriteTest, ReadOnlyFolderIsAUserError) {
  if (::geteuid() == 0)
    GTEST_SKIP() << "running as root: permissions do not stop root from writing";
  fs::create_directory(path("ro"));
  fs::permissions(path("ro"), fs::perms::owner_read | fs::perms::owner_exec);
  const std::string target = path("ro/out.exr");
  testing::expect_user_error(
      [&] {
        write_image(target, testing::ramp_image(2, 2, {"R", "G", "B"}));
      },
      target, "Permission denied");
  fs::permissions(path("ro"), fs::perms::owner_all);
}

TEST_F(WriteTest, SameFileComparesDeviceAndInode) {
  testing::write_bytes(path("a"), "1");
  testing::write_bytes(path("b"), "1");
  fs::create_hard_link(path("a"), path("a_link"));
  fs::create_directory(path("sub"));
  EXPECT_TRUE(same_file(path("a"), path("a")));
  EXPECT_TRUE(same_file(path("a"), path("sub/../a")));
  EXPECT_TRUE(same_file(path("a"), path("a_link")));
  EXPECT_FALSE(same_file(path("a"), path("b")));
  EXPECT_FALSE(same_file(path("a"), path("missing")));
  EXPECT_FALSE(same_file(path("missing"), path("missing")));
}

}  // namespace
}  // namespace darkroom
