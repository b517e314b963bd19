// exrmerge end to end: real files, exit codes, and the one-line messages users see.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>

#include "common/image_io.h"
#include "renderer/merge/merge.h"
#include "tests/renderer/merge/merge_fixtures.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

namespace fs = std::filesystem;

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "in: " << (text)

class ExrmergeCli : public TempDirTest {
 protected:
  Samples samples{6, 5, 32, 11};

  std::string write_part(PartSpec spec) {
    std::string file = path(spec.name);
    write_image(file, make_part_image(samples, spec));
    return file;
  }
  // Runs exrmerge with arguments (paths already quoted where needed); returns the exit code.
  int exrmerge(const std::string& arguments, std::string* output) {
    return run_command(bin_path("exrmerge") + " " + arguments, output);
  }
  static int lines(const std::string& text) {
    return int(std::count(text.begin(), text.end(), '\n'));
  }
};

TEST_F(ExrmergeCli, MergesAndWritesAReMergeablePartial) {
  std::string a = write_part({"a.exr", 0, 8}), b = write_part({"b.exr", 8, 20}),
              c = write_part({"c.exr", 20, 32}), out = path("out.exr");
  std::string output;
  ASSERT_EQ(exrmerge(fmt::format("{} {} {} -o {} -v", a, b, c, out), &output), 0) << output;
  EXPECT_CONTAINS(output, "merged 32 samples (0-32) from 3 parts");
  EXPECT_CONTAINS(output, "mean standard error: R ");
  EXPECT_CONTAINS(output, "b.exr: 12 samples (8-20), seed 7, scene cafe0123");
  EXPECT_EQ(output.find("warning"), std::string::npos) << output;

  MergePart merged = load_part(out);
  EXPECT_EQ(merged.header.info.samples, 32);
  EXPECT_EQ(merged.header.info.ranges, (std::vector<SampleRange>{{0, 32}}));
  ASSERT_GE(merged.image.channel_index(kStderrChannels[1]), 0);
  const std::vector<SampleRange> all{{0, 32}};
  const Image& img = merged.image;
  EXPECT_LE(
      relative_difference(img.at(3, 4, img.channel_index("G")), samples.mean(4 * 6 + 3, 1, all)),
      1e-6);
  EXPECT_LE(relative_difference(img.at(3, 4, img.channel_index(kStderrChannels[1])),
                                samples.standard_error(4 * 6 + 3, 1, all)),
            1e-4);

  // The merged file merges again with more samples.
  std::string d = write_part({"d.exr", 32, 32});  // empty range: zero samples, a warning
  ASSERT_EQ(exrmerge(fmt::format("{} {} -o {}", out, d, path("again.exr")), &output), 0) << output;
  EXPECT_CONTAINS(output, "d.exr: holds no sample");
}

TEST_F(ExrmergeCli, Version) {
  std::string output;
  EXPECT_EQ(exrmerge("--version", &output), 0) << output;
  EXPECT_CONTAINS(output, "Darkroom exrmerge");
}

TEST_F(ExrmergeCli, RefusalsExitNonZeroWithOneLineNamingTheFiles) {
  std::string a = write_part({"a.exr", 0, 8}), out = path("out.exr");
  std::string other_scene = write_part({"other.exr", 8, 16, "beef4567"});
  std::string overlap = write_part({"overlap.exr", 4, 12});
  std::string output;

  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, other_scene, out), &output), 1);
  EXPECT_CONTAINS(output,
                  "exrmerge: error: cannot merge " + other_scene + " with " + a + ": scene hash");
  EXPECT_EQ(lines(output), 1) << output;
  EXPECT_FALSE(fs::exists(out)) << "a refused merge must not write anything";
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {} --force", a, other_scene, out), &output), 0)
      << output;
  EXPECT_CONTAINS(output, "warning: " + other_scene + ": from a different scene");

  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, overlap, out), &output), 1);
  EXPECT_CONTAINS(output, "both hold samples 4-8");
  EXPECT_EQ(lines(output), 1) << output;
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {} --allow-overlap", a, overlap, out), &output), 0)
      << output;

  Samples small(3, 3, 16, 1);  // samples 8-16 below: 16 of them (8 read past the end: ASan)
  std::string tiny = path("tiny.exr");
  write_image(tiny, make_part_image(small, {"tiny.exr", 8, 16}));
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {} --force --allow-overlap", a, tiny, out), &output), 1);
  EXPECT_CONTAINS(output, "cannot merge " + tiny + " with " + a + ": data window 3x3");

  std::string plain_channels = write_part({"nomoments.exr", 8, 16, "cafe0123", 7, 5, false});
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, plain_channels, out), &output), 1);
  EXPECT_CONTAINS(output, "different channels (it lacks moment2.B,moment2.G,moment2.R)");
}

TEST_F(ExrmergeCli, GapIsAnErrorUnlessAllowed) {
  std::string a = write_part({"a.exr", 0, 8}), c = write_part({"c.exr", 16, 32});
  std::string output;
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, c, path("out.exr")), &output), 1) << output;
  EXPECT_CONTAINS(output,
                  "exrmerge: error: samples 8-16 are missing between the merged ranges "
                  "0-8,16-32: the parts do not cover one range");
  EXPECT_FALSE(std::filesystem::exists(path("out.exr")));
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {} --allow-gaps", a, c, path("out.exr")), &output), 0)
      << output;
  EXPECT_CONTAINS(
      output, "exrmerge: warning: samples 8-16 are missing between the merged ranges 0-8,16-32");
}

TEST_F(ExrmergeCli, BadPartFailsByDefaultAndIsSkippedOnRequest) {
  std::string a = write_part({"a.exr", 0, 8}), b = write_part({"b.exr", 8, 16}),
              out = path("out.exr");
  std::string full = write_part({"full.exr", 16, 32});
  // A truncated copy of a valid part, and a file that is no EXR at all.
  std::string truncated = path("truncated.exr"), garbage = path("garbage.exr");
  {
    std::ifstream in(full, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(truncated, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ofstream(garbage, std::ios::binary) << "this is not an EXR file\n";
  }
  std::string output;
  for (const std::string& bad : {truncated, garbage}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(exrmerge(fmt::format("{} {} {} -o {}", a, bad, b, out), &output), 1);
    EXPECT_CONTAINS(output, "exrmerge: error: bad part: ");
    EXPECT_CONTAINS(output, bad);
    EXPECT_EQ(lines(output), 1) << output;
    EXPECT_FALSE(fs::exists(out));

    EXPECT_EQ(exrmerge(fmt::format("{} {} {} -o {} --on-bad-part skip", a, bad, b, out), &output),
              0)
        << output;
    EXPECT_CONTAINS(output, "exrmerge: warning: skipping bad part: ");
    EXPECT_CONTAINS(output, bad);
    EXPECT_CONTAINS(output, "merged 2 of 3 parts; 1 skipped");
    EXPECT_EQ(load_part(out).header.info.samples, 16);
    fs::remove(out);
  }
  EXPECT_EQ(exrmerge(fmt::format("{} -o {} --on-bad-part skip", garbage, out), &output), 1);
  EXPECT_CONTAINS(output, "nothing to merge: all 1 parts were skipped");
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, path("missing.exr"), out), &output), 1);
  EXPECT_CONTAINS(output, "missing.exr");
}

TEST_F(ExrmergeCli, PlainExrAndNonFiniteAreReported) {
  Image plain = Image::rgb(6, 5);
  for (float& v : plain.pixels) v = 0.5f;
  Image other = plain;
  other.at(1, 1, 0) = std::numeric_limits<float>::quiet_NaN();
  write_image(path("p1.exr"), plain);
  write_image(path("p2.exr"), other);
  std::string output;
  ASSERT_EQ(exrmerge(fmt::format("{} {} -o {} -v", path("p1.exr"), path("p2.exr"), path("out.exr")),
                     &output),
            0)
      << output;
  EXPECT_CONTAINS(output,
                  "warning: " + path("p1.exr") + ": no Darkroom attributes; merged as one sample");
  EXPECT_CONTAINS(output, "warning: " + path("p2.exr") + ": 1 pixels hold NaN or infinity");
  EXPECT_CONTAINS(output, "no standard error");
  ReadOptions every_channel;
  every_channel.all_channels = true;
  Image merged = read_image(path("out.exr"), every_channel);
  EXPECT_EQ(merged.at(1, 1, merged.channel_index("R")), 0.5f);
  EXPECT_EQ(merged.at(1, 1, merged.channel_index(kSampleCountChannel)), 1.0f);
  EXPECT_EQ(merged.at(0, 0, merged.channel_index(kSampleCountChannel)), 2.0f);
  // The header survives the file: two samples of unknown index, and merges again.
  MergePart again = load_part(path("out.exr"));
  EXPECT_EQ(again.header.info.samples, 2);
  EXPECT_EQ(again.header.unranged_samples, 2);
}

TEST_F(ExrmergeCli, RefusesToOverwriteAnInputOrTheSameFileTwice) {
  std::string a = write_part({"a.exr", 0, 8}), b = write_part({"b.exr", 8, 16});
  auto size_before = fs::file_size(a);
  std::string output;
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, b, a), &output), 1);
  EXPECT_CONTAINS(output, "refusing to write the output over the input " + a);
  EXPECT_EQ(fs::file_size(a), size_before);
  // The same file under another name: its samples would count twice even without ranges.
  fs::create_hard_link(a, path("alias.exr"));
  EXPECT_EQ(exrmerge(fmt::format("{} {} -o {}", a, path("alias.exr"), path("out.exr")), &output),
            1);
  EXPECT_CONTAINS(output, "are the same file");
}

TEST_F(ExrmergeCli, UsageErrors) {
  std::string a = write_part({"a.exr", 0, 8});
  std::string output;
  EXPECT_EQ(exrmerge(fmt::format("{} -o {} --on-bad-part maybe", a, path("out.exr")), &output), 2);
  EXPECT_CONTAINS(output, "--on-bad-part");
  EXPECT_EQ(exrmerge(fmt::format("{}", a), &output), 2);
  EXPECT_CONTAINS(output, "--output");
  EXPECT_EQ(exrmerge(fmt::format("{} -o {}", a, path("out.png")), &output), 1);
  EXPECT_CONTAINS(output, "must be an .exr");
  EXPECT_EQ(exrmerge("--help", &output), 0);
  EXPECT_CONTAINS(output, "--allow-overlap");
}

}  // namespace
}  // namespace darkroom::testing
