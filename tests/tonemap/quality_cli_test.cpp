// The quality features of `tonemap` end to end: --tmqi and --tmqi-of (the score lines, their
// agreement, the refusals) and the view transforms' exposure.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>

#include "common/image_io.h"
#include "common/synthetic_sky.h"
#include "tests/support/test_support.h"

namespace darkroom {
namespace {

namespace fs = std::filesystem;
using darkroom::testing::bin_path;
using darkroom::testing::run_command;

class QualityCli : public darkroom::testing::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    write_image(path("sky.exr"), make_synthetic_sky({.width = 200, .height = 170}));
  }
  // stdout only: the scores.
  int tonemap(const std::string& args, std::string* out) {
    return run_command(bin_path("tonemap") + " " + args + " 2>/dev/null", out);
  }
  std::set<std::string> files() const {
    std::set<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir())) names.insert(entry.path().filename().string());
    return names;
  }
};

// "<picture>: TMQI Q=<q> S=<s> N=<n>" per line -> picture -> the line's scores.
std::map<std::string, std::string> score_lines(const std::string& out) {
  static const std::regex line(R"((\S+): TMQI (Q=([0-9.]+) S=([0-9.]+) N=([0-9.]+))\n)");
  std::map<std::string, std::string> scores;
  for (std::sregex_iterator it(out.begin(), out.end(), line), end; it != end; ++it) {
    const std::smatch& m = *it;
    for (int g = 3; g <= 5; ++g) {
      const double v = std::stod(m[g]);
      EXPECT_TRUE(v >= 0 && v <= 1) << m[0];
    }
    scores[fs::path(m[1].str()).filename().string()] = m[2];
  }
  return scores;
}

TEST_F(QualityCli, WrittenOutputsAndTheirFilesScoreAlike) {
  std::string written, scored;
  ASSERT_EQ(tonemap(path("sky.exr") + " --op all -o " + path("out.png") + " --tmqi", &written), 0) << written;
  const auto while_written = score_lines(written);
  ASSERT_EQ(while_written.size(), 7u) << written;  // every operator and view transform
  const std::set<std::string> before = files();
  std::string pictures;
  for (const auto& [name, score] : while_written) pictures += " " + path(name);
  ASSERT_EQ(tonemap(path("sky.exr") + " --tmqi-of" + pictures, &scored), 0) << scored;
  EXPECT_EQ(score_lines(scored), while_written);  // the file holds exactly the scored codes
  EXPECT_EQ(files(), before);                     // --tmqi-of writes nothing
}

TEST_F(QualityCli, RefusesWhatItCannotScore) {
  std::string out;
  // --tmqi needs 8-bit codes: a 16-bit PNG or an EXR output is refused before any work.
  EXPECT_NE(tonemap(path("sky.exr") + " -o " + path("x.exr") + " --tmqi", &out), 0);
  EXPECT_NE(tonemap(path("sky.exr") + " -o " + path("x.png") + " --bits 16 --tmqi", &out), 0);
  EXPECT_FALSE(fs::exists(path("x.exr")));
  EXPECT_FALSE(fs::exists(path("x.png")));
  // --tmqi-of: a 16-bit picture fails with its name, the others are still scored.
  ASSERT_EQ(tonemap(path("sky.exr") + " -o " + path("deep.png") + " --bits 16", &out), 0);
  ASSERT_EQ(tonemap(path("sky.exr") + " -o " + path("plain.png"), &out), 0);
  std::string log;
  EXPECT_EQ(run_command(bin_path("tonemap") + " " + path("sky.exr") + " --tmqi-of " + path("deep.png") + " " +
                            path("plain.png"), &log), 1);
  EXPECT_NE(log.find("deep.png: not an 8-bit image"), std::string::npos) << log;
  EXPECT_EQ(score_lines(log).count("plain.png"), 1u) << log;
  // --tmqi-of writes nothing, so an output is a contradiction; and it scores against one input.
  EXPECT_NE(tonemap(path("sky.exr") + " --tmqi-of " + path("plain.png") + " -o " + path("y.png"), &out), 0);
  EXPECT_FALSE(fs::exists(path("y.png")));
  write_image(path("small.exr"), make_synthetic_sky({.width = 160, .height = 170}));
  ASSERT_EQ(tonemap(path("small.exr") + " -o " + path("small.png"), &out), 0);
  EXPECT_NE(run_command(bin_path("tonemap") + " " + path("small.exr") + " --tmqi-of " + path("small.png"), &log), 0);
  EXPECT_NE(log.find("five scales"), std::string::npos) << log;
}

// --view-exposure 1 is the input times 2 for each view transform, and --op all runs them too.
TEST_F(QualityCli, ViewExposureIsTheInputTimesTwoToTheStops) {
  Image doubled = read_image(path("sky.exr"));
  for (float& v : doubled.pixels) v *= 2;
  write_image(path("doubled.exr"), doubled);
  std::string out;
  for (const char* op : {"agx", "pbr-neutral", "aces"}) {
    SCOPED_TRACE(op);
    ASSERT_EQ(tonemap(path("sky.exr") + " --op " + op + " --view-exposure 1 -o " + path("a.png"), &out), 0);
    ASSERT_EQ(tonemap(path("doubled.exr") + " --op " + op + " -o " + path("b.png"), &out), 0);
    ASSERT_EQ(tonemap(path("sky.exr") + " --op " + op + " -o " + path("c.png"), &out), 0);
    EXPECT_EQ(read_image(path("a.png")).pixels, read_image(path("b.png")).pixels);
    EXPECT_NE(read_image(path("a.png")).pixels, read_image(path("c.png")).pixels);
  }
  ASSERT_EQ(tonemap(path("sky.exr") + " --op all --tmqi -o " + path("all.png"), &out), 0);
  EXPECT_EQ(score_lines(out).size(), 7u) << out;
  for (const char* op : {"agx", "pbr-neutral", "aces"}) EXPECT_TRUE(fs::exists(path(std::string("all.") + op + ".png")));
}

// --sheet alone writes the sheet and nothing else; with -o both; a float sheet is refused.
TEST_F(QualityCli, ContactSheetOfEveryOperator) {
  std::string out;
  const std::set<std::string> before = files();
  ASSERT_EQ(tonemap(path("sky.exr") + " --op all --sheet " + path("sheet.png"), &out), 0) << out;
  std::set<std::string> expected = before;
  expected.insert("sheet.png");
  EXPECT_EQ(files(), expected);
  const Image sheet = read_image(path("sheet.png"));
  EXPECT_EQ(sheet.width, 16 + 4 * (480 + 16));  // 7 pictures and the histogram, four to a row
  EXPECT_GT(sheet.height, 2 * 480 * 170 / 200);
  ASSERT_EQ(tonemap(path("sky.exr") + " --op durand -o " + path("d.png") + " --sheet " + path("one.png"), &out), 0);
  EXPECT_TRUE(fs::exists(path("d.png")));
  EXPECT_EQ(read_image(path("one.png")).width, 16 + 2 * (480 + 16));  // one picture and the histogram
  EXPECT_NE(tonemap(path("sky.exr") + " --sheet " + path("sheet.exr"), &out), 0);
  EXPECT_FALSE(fs::exists(path("sheet.exr")));
}

}  // namespace
}  // namespace darkroom
