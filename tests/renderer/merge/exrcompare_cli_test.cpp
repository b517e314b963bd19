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

}  // namespace
}  // namespace darkroom::testing
