// The parallel PNG encoder (common/png_idat.h) against libpng's own serial path, its reference:
// the same filtered rows byte for byte for every fixed filter, bit depth and channel count, over
// many segments (so the stitching of the zlib stream and the primed windows are exercised); the
// same pixels with the adaptive filter, whose choice per row may differ from libpng's; a file
// about the size libpng writes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "common/image_codecs.h"
#include "common/image_io.h"
#include "tests/common/io_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;
using testing::TempDirTest;
using PngEncoderTest = TempDirTest;

// Smooth ramps, flat bands and noise, so that the filters and the heuristic have work to do.
Image mixed_image(int width, int height, bool alpha) {
  Image image = alpha ? Image::rgba(width, height) : Image::rgb(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < image.channels; ++c)
        image.at(x, y, c) = y % 40 < 10   ? 0.5f
                            : y % 40 < 20 ? float(x) / float(width)
                            : y % 40 < 30 ? float(x * y % 977) / 976.0f
                                          : float((x * 37 + y * 91 + c * 13) % 101) / 100.0f;
  return image;
}

std::size_t filtered_size(const Image& image, int bits) {
  return std::size_t(image.height) * (1 + std::size_t(image.width) * image.channels * (bits / 8));
}

TEST_F(PngEncoderTest, FixedFiltersGiveLibpngsRowsOverManySegments) {
  for (int bits : {8, 16})
    for (bool alpha : {false, true})
      for (const char* filter : {"none", "sub", "up", "avg", "paeth"}) {
        SCOPED_TRACE(fmt::format("{} bits, alpha {}, {}", bits, alpha, filter));
        const Image image = mixed_image(37, 23, alpha);
        WriteOptions options;
        options.bits = bits;
        options.png_filter = filter;
        write_png(path("ref.png"), "ref.png", image, options, PngEncoder::libpng);
        write_png(path("par.png"), "par.png", image, options, PngEncoder::parallel, /*segment_rows=*/4);
        const std::size_t size = filtered_size(image, bits);
        const std::string reference = testing::png_filtered_rows(path("ref.png"), size);
        ASSERT_EQ(reference.size(), size);
        EXPECT_TRUE(testing::png_filtered_rows(path("par.png"), size) == reference);
      }
}

// Segments longer than deflate's 32 KiB window, each primed with the one before: one stream, and
// hardly larger than libpng's serial one.
TEST_F(PngEncoderTest, LargeImageInSegmentsDecodesAndCompressesLikeLibpng) {
  const Image image = mixed_image(700, 480, false);  // 2101 bytes a row: 16 rows fill the window
  WriteOptions options;
  options.png_filter = "avg";  // one filter: libpng's rows byte for byte
  write_png(path("ref.png"), "ref.png", image, options, PngEncoder::libpng);
  write_png(path("par.png"), "par.png", image, options, PngEncoder::parallel, /*segment_rows=*/50);
  const std::size_t size = filtered_size(image, 8);
  EXPECT_TRUE(testing::png_filtered_rows(path("par.png"), size) ==
              testing::png_filtered_rows(path("ref.png"), size));
  const double ratio = double(fs::file_size(path("par.png"))) / double(fs::file_size(path("ref.png")));
  EXPECT_LT(ratio, 1.001);  // measured 1.00016; 1.005 without the primed windows
  EXPECT_EQ(read_image(path("par.png")).pixels, read_image(path("ref.png")).pixels);
}

TEST_F(PngEncoderTest, AdaptiveFilterAndEveryLevelDecodeToLibpngsPixels) {
  const Image image = mixed_image(61, 45, true);
  for (int level : {0, 1, 6, 9}) {
    SCOPED_TRACE(level);
    WriteOptions options;
    options.png_filter = "adaptive";
    options.png_level = level;
    write_png(path("ref.png"), "ref.png", image, options, PngEncoder::libpng);
    write_png(path("par.png"), "par.png", image, options, PngEncoder::parallel, /*segment_rows=*/7);
    EXPECT_EQ(read_image(path("par.png")).pixels, read_image(path("ref.png")).pixels);
  }
}

// Every deflate strategy carries libpng's filtered rows over many segments, so the pixels are the
// same whichever is chosen.
TEST_F(PngEncoderTest, EveryStrategyGivesLibpngsRows) {
  const Image image = mixed_image(300, 200, false);
  WriteOptions options;
  options.png_filter = "avg";
  write_png(path("ref.png"), "ref.png", image, options, PngEncoder::libpng);
  const std::size_t size = filtered_size(image, 8);
  const std::string reference = testing::png_filtered_rows(path("ref.png"), size);
  for (const char* strategy : {"sampled", "rle", "filtered"}) {
    SCOPED_TRACE(strategy);
    options.png_strategy = strategy;
    write_png(path("par.png"), "par.png", image, options, PngEncoder::parallel, /*segment_rows=*/16);
    EXPECT_TRUE(testing::png_filtered_rows(path("par.png"), size) == reference);
    write_png(path("lib.png"), "lib.png", image, options, PngEncoder::libpng);
    EXPECT_TRUE(testing::png_filtered_rows(path("lib.png"), size) == reference);
  }
}

// sampled takes, segment by segment, the strategy that deflates the segment smaller: rle on runs
// of four equal bytes (which zlib's filtered strategy codes as literals: it drops matches shorter
// than six), filtered on a repeated texture (which run lengths cannot see), and on an image whose
// segments alternate between the two, less than either.
TEST_F(PngEncoderTest, SampledTakesTheSmallerStrategyPerSegment) {
  const int w = 256, h = 256;
  Image runs = Image::rgb(w, h), texture = Image::rgb(w, h), both = Image::rgb(w, h);
  std::uint32_t state = 12345;
  const auto random_byte = [&] {
    state = state * 1664525u + 1013904223u;
    return int(state >> 24);
  };
  // runs: each row the one above plus a random step per group of four bytes, so that the up
  // filter leaves runs of four equal residuals.
  std::vector<int> codes(std::size_t(w) * 3), steps(codes.size() / 4);
  for (int& c : codes) c = random_byte();
  for (int y = 0; y < h; ++y) {
    for (int& d : steps) d = random_byte();
    for (std::size_t i = 0; i < codes.size(); ++i) {
      if (y > 0) codes[i] = (codes[i] + steps[i / 4]) & 255;
      runs.pixels[std::size_t(y) * codes.size() + i] = float(codes[i]) / 255.0f;
    }
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        texture.at(x, y, c) = float((x * 7 % 13) * 11 + (x * 3 % 7) * 5 * (y % 3) + c * 3) / 255.0f;
        both.at(x, y, c) = (y / 32) % 2 ? runs.at(x, y, c) : texture.at(x, y, c);
      }
  const auto bytes = [&](const Image& image, const char* strategy) {
    WriteOptions options;
    options.png_strategy = strategy;
    options.png_filter = "up";
    write_png(path("s.png"), "s.png", image, options, PngEncoder::parallel, /*segment_rows=*/32);
    return double(fs::file_size(path("s.png")));
  };
  EXPECT_LT(bytes(runs, "rle"), 0.8 * bytes(runs, "filtered"));  // the premises
  EXPECT_LT(bytes(texture, "filtered"), 0.8 * bytes(texture, "rle"));
  EXPECT_EQ(bytes(runs, "sampled"), bytes(runs, "rle"));
  EXPECT_EQ(bytes(texture, "sampled"), bytes(texture, "filtered"));
  EXPECT_LT(bytes(both, "sampled"), 0.95 * std::min(bytes(both, "rle"), bytes(both, "filtered")));
}

// The sampled filter (avg or paeth per segment): libpng's pixels for odd sizes, one row or one
// column, 8 and 16 bits, with and without alpha, segments of 1 to 7 rows (so that the 32 KiB
// dictionary of a segment spans rows of several earlier ones, filtered each by its own choice),
// every strategy and a few levels; the stream inflates to exactly the filtered rows' size.
TEST_F(PngEncoderTest, SampledFilterDecodesToLibpngsPixels) {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{1, 9}, std::pair{9, 1}, std::pair{37, 23}, std::pair{61, 45}})
    for (int bits : {8, 16})
      for (bool alpha : {false, true})
        for (int rows : {1, 3, 7})
          for (const char* strategy : {"sampled", "rle", "filtered"}) {
            SCOPED_TRACE(fmt::format("{}x{}, {} bits, alpha {}, {} rows, {}", w, h, bits, alpha, rows, strategy));
            const Image image = mixed_image(w, h, alpha);
            WriteOptions options;
            options.bits = bits;
            options.png_filter = "sampled";
            options.png_strategy = strategy;
            options.png_level = rows == 3 ? 9 : 6;
            write_png(path("ref.png"), "ref.png", image, options, PngEncoder::libpng);
            write_png(path("par.png"), "par.png", image, options, PngEncoder::parallel, rows);
            EXPECT_EQ(testing::png_filtered_rows(path("par.png"), filtered_size(image, bits)).size(),
                      filtered_size(image, bits));
            EXPECT_EQ(read_image(path("par.png")).pixels, read_image(path("ref.png")).pixels);
          }
}

// The sampled filter takes paeth on a plane (a·x + b·y: paeth predicts it exactly) and avg on
// codes made by avg's own prediction plus a random 0 or 1, segment by segment, and on an image
// whose segments alternate between the two it writes a smaller file than either filter alone,
// each row carrying its segment's filter type.
TEST_F(PngEncoderTest, SampledFilterTakesTheSmallerFilterPerSegment) {
  const int w = 256, h = 256, rows = 32;
  const std::size_t n = std::size_t(w) * 3;
  std::uint32_t state = 777;
  // kind(y): 0 plane, 1 avg's prediction plus noise.
  const auto make = [&](auto kind) {
    Image image = Image::rgb(w, h);
    std::vector<int> above(n, 0), row(n);
    for (int y = 0; y < h; ++y) {
      for (std::size_t i = 0; i < n; ++i) {
        state = state * 1664525u + 1013904223u;
        const int left = i >= 3 ? row[i - 3] : 0;
        row[i] = kind(y) == 0 ? int(3 * (i / 3) + 5 * std::size_t(y) + 40 * (i % 3)) % 256
                              : ((left + above[i]) / 2 + int(state >> 31)) % 256;
        image.pixels[std::size_t(y) * n + i] = float(row[i]) / 255.0f;
      }
      above = row;
    }
    return image;
  };
  const Image plane = make([](int) { return 0; }), noisy = make([](int) { return 1; });
  const Image both = make([&](int y) { return (y / rows) % 2 == 0 ? 1 : 0; });
  const auto bytes = [&](const Image& image, const char* filter) {
    WriteOptions options;
    options.png_filter = filter;
    write_png(path("f.png"), "f.png", image, options, PngEncoder::parallel, rows);
    return double(fs::file_size(path("f.png")));
  };
  EXPECT_LT(bytes(plane, "paeth"), 0.9 * bytes(plane, "avg"));  // the premises
  EXPECT_LT(bytes(noisy, "avg"), 0.9 * bytes(noisy, "paeth"));
  EXPECT_LT(bytes(plane, "sampled"), 0.9 * bytes(plane, "avg"));
  EXPECT_EQ(bytes(noisy, "sampled"), bytes(noisy, "avg"));  // paeth drops out on the sample
  EXPECT_LT(bytes(both, "sampled"), 0.95 * std::min(bytes(both, "avg"), bytes(both, "paeth")));
  // Each row carries the filter type of its segment: avg (3) for the noisy ones, paeth (4).
  const std::size_t stride = 1 + n;
  const auto types = [&](const Image& image) {
    bytes(image, "sampled");
    const std::string filtered = testing::png_filtered_rows(path("f.png"), stride * h);
    std::string t;
    for (int y = 0; y < h; y += rows) t += char('0' + filtered[std::size_t(y) * stride]);
    return t;
  };
  EXPECT_EQ(types(plane), "44444444");
  EXPECT_EQ(types(noisy), "33333333");
  EXPECT_EQ(types(both), "34343434");
  bytes(both, "sampled");
  const std::string filtered = testing::png_filtered_rows(path("f.png"), stride * h);
  for (int y = 0; y < h; ++y)
    EXPECT_EQ(int(filtered[std::size_t(y) * stride]), (y / rows) % 2 ? 4 : 3) << "row " << y;
}

// One row, one pixel: a single segment that is also the last.
TEST_F(PngEncoderTest, TinyImages) {
  for (const auto& [w, h] : {std::pair{1, 1}, std::pair{1, 9}, std::pair{9, 1}}) {
    const Image image = mixed_image(w, h, false);
    write_png(path("ref.png"), "ref.png", image, WriteOptions{}, PngEncoder::libpng);
    write_png(path("par.png"), "par.png", image, WriteOptions{}, PngEncoder::parallel, 1);
    EXPECT_EQ(read_image(path("par.png")).pixels, read_image(path("ref.png")).pixels) << w << "x" << h;
  }
}

}  // namespace
}  // namespace darkroom
