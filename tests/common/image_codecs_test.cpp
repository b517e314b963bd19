// Which codec handles what (common/image_codecs.h): EXR in and out, PNG and JPEG out never load
// OpenImageIO; the other formats load its module on first use. This binary does not link
// OpenImageIO itself, so the process holds it only if image_io loaded it. Also the native
// writers' details that the other I/O tests do not reach: EXR's standard attribute names and
// types, the all-channels order, PNG text outside ASCII.
#include <ImfFloatAttribute.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <dlfcn.h>
#include <gtest/gtest.h>

#include "common/image_io.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

using testing::TempDirTest;
using CodecTest = TempDirTest;

bool loaded(const char* library) {
  void* handle = ::dlopen(library, RTLD_NOLOAD | RTLD_LAZY);
  if (handle) ::dlclose(handle);
  return handle != nullptr;
}

Image ramp(int width, int height, std::vector<std::string> channels) {
  Image image(width, height, std::move(channels));
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i % 251) / 250.0f;
  return image;
}

TEST_F(CodecTest, ExrPngAndJpegWritesNeverLoadOpenImageIO) {
  ASSERT_FALSE(loaded("libdarkroom_oiio.so"));
  const Image image = ramp(33, 17, {"R", "G", "B", "A"});
  WriteOptions half;
  half.exr_pixel_type = ExrPixelType::Half;
  write_image(path("float.exr"), image);
  write_image(path("half.exr"), image, half);
  EXPECT_EQ(read_image(path("float.exr")).pixels, image.pixels);
  EXPECT_EQ(read_image(path("half.exr")).width, 33);
  write_image(path("out.png"), image);
  write_image(path("out.jpg"), image);  // libjpeg-turbo, not OpenImageIO's JPEG writer
  ReadOptions all;
  all.all_channels = true;
  EXPECT_EQ(read_image(path("float.exr"), all).channels, 4);
  EXPECT_FALSE(loaded("libdarkroom_oiio.so"));
  EXPECT_FALSE(loaded("libOpenImageIO.so.2.4"));
}

TEST_F(CodecTest, OtherFormatsLoadTheModuleOnFirstUse) {
  ASSERT_FALSE(loaded("libdarkroom_oiio.so"));
  const Image image = ramp(8, 5, {"R", "G", "B"});
  write_image(path("out.tif"), image);  // TIFF is written through OpenImageIO...
  EXPECT_TRUE(loaded("libdarkroom_oiio.so"));
  EXPECT_TRUE(loaded("libOpenImageIO.so.2.4"));
  const Image back = read_image(path("out.tif"));  // ...and read back through it
  ASSERT_EQ(back.pixels.size(), image.pixels.size());
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    EXPECT_NEAR(back.pixels[i], image.pixels[i], 0.5f / 255 + 1e-6f) << i;
}

// OpenImageIO's names for EXR's standard attributes go back under EXR's names and types, and
// read back under OpenImageIO's names.
TEST_F(CodecTest, ExrStandardAttributesKeepTheirEXRNamesAndTypes) {
  Image image = ramp(4, 3, {"R", "G", "B"});
  image.attributes["Copyright"] = std::string("Darkroom tests");
  image.attributes["ImageDescription"] = std::string("a ramp");
  image.attributes["ExposureTime"] = 0.25;  // a double here; EXR's expTime is a float
  image.attributes["PixelAspectRatio"] = 2.0f;
  write_image(path("std.exr"), image);

  const Imf::InputFile file(path("std.exr").c_str());
  const Imf::Header& header = file.header();
  ASSERT_NE(header.findTypedAttribute<Imf::StringAttribute>("owner"), nullptr);
  EXPECT_EQ(header.typedAttribute<Imf::StringAttribute>("owner").value(), "Darkroom tests");
  EXPECT_EQ(header.typedAttribute<Imf::StringAttribute>("comments").value(), "a ramp");
  ASSERT_NE(header.findTypedAttribute<Imf::FloatAttribute>("expTime"), nullptr);
  EXPECT_EQ(header.typedAttribute<Imf::FloatAttribute>("expTime").value(), 0.25f);
  EXPECT_EQ(header.pixelAspectRatio(), 2.0f);
  EXPECT_EQ(header.find("Copyright"), header.end());

  const Image back = read_image(path("std.exr"));
  EXPECT_EQ(std::get<std::string>(back.attributes.at("Copyright")), "Darkroom tests");
  EXPECT_EQ(std::get<float>(back.attributes.at("ExposureTime")), 0.25f);
}

// Every channel, colour first per layer; the others by name (the order exrmerge relies on).
TEST_F(CodecTest, AllChannelsComeColourFirstPerLayer) {
  const Image image = ramp(3, 2, {"zeta", "A", "B", "G", "R", "diffuse.R", "diffuse.G", "albedo.B", "Z", "Y"});
  write_image(path("layers.exr"), image);
  ReadOptions all;
  all.all_channels = true;
  const Image back = read_image(path("layers.exr"), all);
  EXPECT_EQ(back.channel_names, (std::vector<std::string>{"R", "G", "B", "Y", "A", "Z", "zeta",
                                                          "albedo.B", "diffuse.R", "diffuse.G"}));
  for (std::size_t c = 0; c < back.channel_names.size(); ++c) {
    const int source = image.channel_index(back.channel_names[c]);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 3; ++x) EXPECT_EQ(back.at(x, y, int(c)), image.at(x, y, source));
  }
}

// Text outside ASCII goes into an iTXt chunk (UTF-8), which reads back unchanged; a keyword PNG
// cannot hold (over 79 characters) is left out rather than failing the write.
TEST_F(CodecTest, PngTextBeyondAsciiAndOverlongKeywords) {
  Image image = ramp(4, 4, {"R", "G", "B"});
  image.attributes["darkroom:input"] = std::string("caf\xc3\xa9.exr");
  image.attributes[std::string(80, 'k')] = std::string("dropped");
  write_image(path("text.png"), image);
  const Image back = read_image(path("text.png"));
  EXPECT_EQ(std::get<std::string>(back.attributes.at("darkroom:input")), "caf\xc3\xa9.exr");
  EXPECT_EQ(back.attributes.count(std::string(80, 'k')), 0u);
}

}  // namespace
}  // namespace darkroom
