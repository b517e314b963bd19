// exrcompare end to end: its verdict line and exit status (0 pass, 1 fail, 2 cannot compare).
#include <gtest/gtest.h>

#include "common/image_io.h"
#include "tests/renderer/merge/merge_fixtures.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "in: " << (text)

class ExrcompareCli : public TempDirTest {
 protected:
  Samples samples{6, 5, 1024, 3};  // many samples: their skewed values then give normal means
  std::string write_part(PartSpec spec, float scale = 1) {
    Image image = make_part_image(samples, spec);
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x)
        for (int c = 0; c < 3; ++c) image.at(x, y, c) *= scale;
    write_image(path(spec.name), image);
    return path(spec.name);
  }
  int exrcompare(const std::string& arguments, std::string* output) {
    return run_command(bin_path("exrcompare") + " " + arguments, output);
  }
};

TEST_F(ExrcompareCli, PassFailAndUsage) {
  // Two halves of the same samples: the same picture.
  const std::string ref = write_part({"ref.exr", 0, 512}),
                    ours = write_part({"ours.exr", 512, 1024});
  std::string out;
  EXPECT_EQ(exrcompare(ours + " " + ref, &out), 0) << out;
  EXPECT_CONTAINS(out, "PASS: 90 of 90 pixel channels pass");
  EXPECT_CONTAINS(out, "512 vs 512 samples");
  EXPECT_CONTAINS(out, "  pixel (");  // the worst ones listed

  const std::string bright = write_part({"bright.exr", 512, 1024}, 1.2f);
  EXPECT_EQ(exrcompare(bright + " " + ref, &out), 1) << out;
  EXPECT_CONTAINS(out, "FAIL: ");

  EXPECT_EQ(exrcompare(ours, &out), 2) << out;
  EXPECT_CONTAINS(out, "exrcompare: error: ");
  EXPECT_EQ(exrcompare(ours + " " + path("missing.exr"), &out), 2) << out;
  EXPECT_CONTAINS(out, "missing.exr");
  PartSpec no_moments{"nomoments.exr", 0, 512};
  no_moments.moments = false;
  EXPECT_EQ(exrcompare(ours + " " + write_part(no_moments), &out), 2) << out;
  EXPECT_CONTAINS(out, "nomoments.exr: no moment2.R channel");
  EXPECT_EQ(exrcompare("--alpha 2 " + ours + " " + ref, &out), 2) << out;
  EXPECT_CONTAINS(out, "--alpha 2");
}

// Mitsuba's files: a plain reference and its variance image, tested in X, Y, Z. Mitsuba's
// statistic leaves the reference's noise out, so the reference has 7 times our samples.
TEST_F(ExrcompareCli, MitsubaReferenceAndVarianceImage) {
  PartSpec plain_spec{"ref.exr", 0, 896};
  plain_spec.moments = false;
  Image reference = make_part_image(samples, plain_spec);
  Image variance = Image::rgb(reference.width, reference.height);
  const std::vector<SampleRange> range{{0, 896}};
  for (int y = 0; y < reference.height; ++y)
    for (int x = 0; x < reference.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int p = y * reference.width + x;
        const double mean = samples.mean(p, c, range);
        variance.at(x, y, c) = float(samples.mean(p, c, range, true) - mean * mean);
      }
  reference.attributes.clear();  // as another renderer writes it: no darkroom:* fields
  write_image(path("plain_ref.exr"), reference);
  write_image(path("plain_ref_var.exr"), variance);
  const std::string ours = write_part({"ours.exr", 896, 1024});
  const std::string args = " " + path("plain_ref.exr") + " --reference-variance " +
                           path("plain_ref_var.exr");
  std::string out;
  EXPECT_EQ(exrcompare("--mitsuba " + ours + args, &out), 0) << out;
  EXPECT_CONTAINS(out, "PASS: 90 of 90 pixel channels pass");
  EXPECT_CONTAINS(out, "128 vs the reference's variance image samples");
  EXPECT_CONTAINS(out, "mean ratio ");
  const std::string bright = write_part({"bright.exr", 896, 1024}, 1.2f);
  EXPECT_EQ(exrcompare("--mitsuba " + bright + args, &out), 1) << out;
  const std::size_t at = out.find("mean ratio ");
  ASSERT_NE(at, std::string::npos) << out;
  EXPECT_NEAR(std::stod(out.substr(at + 11)), 1.2, 0.02) << out;
  // The worst pixels name X, Y, Z channels.
  EXPECT_TRUE(out.find(") X: ") != std::string::npos || out.find(") Y: ") != std::string::npos ||
              out.find(") Z: ") != std::string::npos)
      << out;
  EXPECT_EQ(exrcompare("--mitsuba " + ours + " " + path("plain_ref.exr"), &out), 2) << out;
  EXPECT_CONTAINS(out, "or a variance image");
}

}  // namespace
}  // namespace darkroom::testing
