// The render executable end to end: options, the EXR it writes, one-line errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "common/image_io.h"
#include "common/partial_render.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

class RenderCliTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    std::string body = R"(<default name="albedo" value="0.5"/>
  <shape type="sphere"><bsdf type="diffuse"><rgb name="reflectance" value="$albedo"/></bsdf></shape>
  <emitter type="point"><point name="position" x="0" y="3" z="-3"/><rgb name="intensity" value="10"/></emitter>)";
    write_text(path("s.xml"), scene_xml(16, 12, "0,0,-4", "0,0,0", "0,1,0", 40, body));
  }
  int render(const std::string& args, std::string* output = nullptr) {
    return run_command(bin_path("render") + " " + path("s.xml") + " " + args, output);
  }
};

TEST_F(RenderCliTest, Version) {
  std::string log;
  EXPECT_EQ(run_command(bin_path("render") + " --version", &log), 0) << log;
  EXPECT_NE(log.find("Darkroom render"), std::string::npos) << log;
}

TEST_F(RenderCliTest, WritesAPartialRenderExr) {
  std::string log;
  ASSERT_EQ(render("--spp 3 --sample-offset 5 --seed 9 --max-depth 3 --threads 2 --aov "
                   "albedo,normal -D albedo=0.3 -o " +
                       path("out.exr"),
                   &log),
            0)
      << log;
  ReadOptions options;
  options.all_channels = true;
  Image image = read_image(path("out.exr"), options);
  EXPECT_EQ(image.width, 16);
  EXPECT_EQ(image.height, 12);
  for (const char* c :
       {"R", "G", "B", "moment2.R", "moment2.G", "moment2.B", "albedo.R", "normal.Z"})
    EXPECT_GE(image.channel_index(c), 0) << c;
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(image.attributes, info));
  EXPECT_EQ(info.samples, 3);
  EXPECT_EQ(info.ranges, (std::vector<SampleRange>{{5, 8}}));
  EXPECT_EQ(info.seed, 9u);
  EXPECT_EQ(info.max_depth, 3);
  EXPECT_EQ(info.scene_hash.size(), 16u);
  EXPECT_NEAR(image.at(8, 6, image.channel_index("albedo.R")), 0.3f, 1e-6f);
  // No temporary files left next to the output.
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir()))
    files += entry.path().extension() != ".xml";
  EXPECT_EQ(files, 1);
}

TEST_F(RenderCliTest, SamplerOptionOverridesTheScenesAndIsInTheHeader) {
  // The scene says independent; --sampler sobol overrides it; other names are usage errors.
  std::string log;
  auto sampler_of = [&](const std::string& args) {
    EXPECT_EQ(render("--spp 2 -q -o " + path("o.exr") + " " + args, &log), 0) << log;
    PartialRenderInfo info;
    EXPECT_TRUE(load_partial_info(read_image(path("o.exr")).attributes, info));
    return info.sampler;
  };
  EXPECT_EQ(sampler_of(""), "independent");
  EXPECT_EQ(sampler_of("--sampler sobol"), "sobol");
  EXPECT_EQ(sampler_of("--sampler independent"), "independent");
  EXPECT_NE(render("--spp 2 -o " + path("o.exr") + " --sampler halton", &log), 0);
  EXPECT_NE(log.find("--sampler"), std::string::npos) << log;
}

// --strategy: three estimators of one image. An area light over a diffuse floor and sphere, so
// that BSDF sampling finds the light too; independent samples so the moment2 channel's standard
// error is the error of the mean.
TEST_F(RenderCliTest, StrategiesAgreeInExpectationAndAreInTheHeader) {
  const std::string body = R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="3"/><rotate x="1" angle="-90"/><translate y="-1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.7"/></bsdf></shape>
  <shape type="sphere"><float name="radius" value="0.6"/><bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf></shape>
  <shape type="rectangle"><transform name="toWorld"><scale value="0.8"/><rotate x="1" angle="90"/><translate y="1.5"/></transform>
    <emitter type="area"><rgb name="radiance" value="4"/></emitter></shape>)";
  write_text(path("area.xml"), scene_xml(16, 12, "0,0.5,-4", "0,0,0", "0,1,0", 50, body, 3));
  std::map<std::string, ChannelStats> stats;
  for (const std::string strategy : {"mis", "bsdf", "light"}) {
    std::string log;
    const std::string out = path(strategy + ".exr");
    ASSERT_EQ(run_command(bin_path("render") + " -q " + path("area.xml") + " --sampler independent --spp 256 --strategy " +
                              strategy + " -o " + out,
                          &log),
              0)
        << log;
    ReadOptions options;
    options.all_channels = true;
    const Image image = read_image(out, options);
    PartialRenderInfo info;
    ASSERT_TRUE(load_partial_info(image.attributes, info));
    EXPECT_EQ(info.strategy, strategy);
    stats[strategy] = channel_stats(image, 0);
    std::printf("strategy %s: %.5f +- %.5f\n", strategy.c_str(), stats[strategy].mean,
                stats[strategy].standard_error);
  }
  ASSERT_GT(stats["mis"].mean, 0.01);  // the light reaches the film
  for (const char* other : {"bsdf", "light"}) {
    const double both = std::hypot(stats["mis"].standard_error, stats[other].standard_error);
    EXPECT_NEAR(stats[other].mean, stats["mis"].mean, 4 * both) << other;
  }
  // Without --strategy: MIS, recorded as such.
  std::string log;
  ASSERT_EQ(render("--spp 1 -q -o " + path("d.exr"), &log), 0) << log;
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(read_image(path("d.exr")).attributes, info));
  EXPECT_EQ(info.strategy, "mis");
}

TEST_F(RenderCliTest, BadStrategyIsOneLineAndMixedStrategiesDoNotMerge) {
  std::string log;
  EXPECT_NE(render("--spp 1 --strategy nee -o " + path("o.exr"), &log), 0);
  EXPECT_EQ(log, "render: --strategy nee: must be mis, bsdf or light\n");
  // Mitsuba's direct integrator has its own emitter_samples / bsdf_samples: --strategy is refused.
  write_text(path("d.xml"), R"(<scene version="3.0.0"><integrator type="direct"/>
  <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
    <integer name="height" value="4"/></film></sensor><shape type="sphere"/></scene>)");
  EXPECT_NE(run_command(bin_path("render") + " " + path("d.xml") + " --strategy light -o " + path("d.exr"), &log), 0);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find("--strategy light: the scene's integrator is 'direct', whose emitter_samples and bsdf_samples"),
            std::string::npos)
      << log;
  // Two halves of one range under two strategies: exrmerge refuses them, naming both.
  ASSERT_EQ(render("-q --spp 2 --strategy mis -o " + path("a.exr"), &log), 0) << log;
  ASSERT_EQ(render("-q --spp 2 --sample-offset 2 --strategy bsdf -o " + path("b.exr"), &log), 0) << log;
  EXPECT_NE(run_command(bin_path("exrmerge") + " " + path("a.exr") + " " + path("b.exr") + " -o " + path("m.exr"), &log), 0);
  EXPECT_NE(log.find("strategy bsdf differs from mis"), std::string::npos) << log;
  ASSERT_EQ(render("-q --spp 2 --sample-offset 2 --strategy mis -o " + path("b.exr"), &log), 0) << log;
  EXPECT_EQ(run_command(bin_path("exrmerge") + " " + path("a.exr") + " " + path("b.exr") + " -o " + path("m.exr"), &log), 0)
      << log;
}

TEST_F(RenderCliTest, CropAndTimeLimit) {
  std::string log;
  ASSERT_EQ(render("--spp 100000000 --time-limit 0.5 --crop 2,2,10,8 -o " + path("t.exr"), &log), 0)
      << log;
  ReadOptions options;
  options.all_channels = true;
  Image image = read_image(path("t.exr"), options);
  EXPECT_EQ(image.width, 8);
  EXPECT_EQ(image.height, 6);
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(image.attributes, info));
  EXPECT_GE(info.samples, 1);
  EXPECT_LT(info.samples, 100000000);
}

TEST_F(RenderCliTest, StatsAndEmbreeBenchmarkMode) {
  std::string log;
  ASSERT_EQ(render("--spp 2 --stats -q -o " + path("s.exr"), &log), 0) << log;
  for (const char* key :
       {"scene_load_s", "bvh_build_s", "paths 384\n", "paths_per_s", "rays_per_s",
        "bvh_build_cpu_s", "bvh_mb"})
    EXPECT_NE(log.find(key), std::string::npos) << key << " in " << log;
  ASSERT_EQ(render("--spp 1 --bench-embree -q", &log), 0) << log;
  EXPECT_NE(log.find("embree_intersect_rays_per_s"), std::string::npos) << log;
  EXPECT_NE(log.find("embree_occluded_rays_per_s"), std::string::npos) << log;
  // -D before the scene takes one value: the scene stays the positional argument.
  EXPECT_EQ(run_command(bin_path("render") + " -D albedo=0.2 -Dunused=1 " + path("s.xml") +
                            " --spp 1 -q -o " + path("d.exr"),
                        &log),
            0)
      << log;
  EXPECT_NE(render("--spp 1", &log), 0);  // no -o outside the benchmark mode
  EXPECT_NE(log.find("-o"), std::string::npos) << log;
}

TEST_F(RenderCliTest, ErrorsAreOneLineAndNonZero) {
  std::string log;
  EXPECT_NE(
      run_command(bin_path("render") + " " + path("missing.xml") + " -o " + path("x.exr"), &log),
      0);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  EXPECT_NE(log.find("missing.xml"), std::string::npos) << log;
  EXPECT_NE(render("--crop 1,2,3 -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("--crop"), std::string::npos) << log;
  EXPECT_NE(render("--crop 0,0,100,100 -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("--crop"), std::string::npos) << log;
  EXPECT_NE(render("-D broken -o " + path("x.exr"), &log), 0);
  EXPECT_NE(log.find("-D broken"), std::string::npos) << log;
  EXPECT_FALSE(std::filesystem::exists(path("x.exr")));
}

std::string testing_read(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Hostile scenes and options are refused or bounded, in one line, fast.
TEST_F(RenderCliTest, DirectIntegratorRecordsDepthTwoAndRefusesMaxDepth) {
  write_text(path("d.xml"), R"(<scene version="3.0.0"><integrator type="direct"/>
  <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
    <integer name="height" value="4"/></film></sensor><shape type="sphere"/></scene>)");
  std::string log;
  EXPECT_NE(run_command(bin_path("render") + " " + path("d.xml") + " --max-depth 3 -o " + path("d.exr"), &log), 0);
  EXPECT_NE(log.find("--max-depth 3: the scene's integrator is 'direct'"), std::string::npos) << log;
  ASSERT_EQ(run_command(bin_path("render") + " -q " + path("d.xml") + " --spp 1 -o " + path("d.exr"), &log), 0) << log;
  PartialRenderInfo info;
  load_partial_info(read_image(path("d.exr")).attributes, info);
  EXPECT_EQ(info.max_depth, 2);
}

TEST_F(RenderCliTest, ResourceLimitsAreOneLineAndBounded) {
  std::string log;
  auto one_line_error = [&](const std::string& command, const std::string& word) {
    SCOPED_TRACE(command);
    const auto start = std::chrono::steady_clock::now();
    EXPECT_NE(run_command(command, &log), 0);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
    EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
    EXPECT_NE(log.find(word), std::string::npos) << log;
  };
  const std::string render = bin_path("render") + " ";
  write_text(path("self.xml"), R"(<scene version="0.6.0"><include filename="self.xml"/></scene>)");
  one_line_error(render + path("self.xml") + " -o " + path("x.exr"), "nested");
  // A PLY header declaring a billion faces over 36 bytes of data.
  write_text(path("big.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
                              "property float y\nproperty float z\nelement face 1000000000\n"
                              "property list uchar int vertex_indices\nend_header\n" + std::string(36, '\0'));
  const std::string ply = R"(<shape type="ply"><string name="filename" value="big.ply"/></shape>)";
  write_text(path("ply.xml"), scene_xml(8, 8, "0,0,-4", "0,0,0", "0,1,0", 40, ply));
  one_line_error(render + path("ply.xml") + " -o " + path("x.exr"), "big.ply");
  one_line_error(render + path("s.xml") + " --spp 2 --sample-offset 9223372036854775807 -o " + path("x.exr"),
                 "--sample-offset");
  one_line_error(render + path("s.xml") + " --spp -5 -o " + path("x.exr"), "--spp -5");
  one_line_error(render + path("s.xml") + " -D res=1 --crop 20,20,30,30 -o " + path("x.exr"), "--crop");
  // A film side of 2^32 + 1 is refused as read, not truncated to 1 pixel.
  write_text(path("wide.xml"), scene_xml(16, 12, "0,0,-4", "0,0,0", "0,1,0", 40, "<shape type=\"sphere\"/>"));
  std::string wide = testing_read(path("wide.xml"));
  wide.replace(wide.find("value=\"16\""), 10, "value=\"4294967297\"");
  write_text(path("wide.xml"), wide);
  one_line_error(render + path("wide.xml") + " -o " + path("x.exr"), "4294967297");
  EXPECT_FALSE(std::filesystem::exists(path("x.exr")));
  // 2^40 samples per pixel is a request, not an error: --time-limit bounds it to whole samples.
  ASSERT_EQ(run_command(render + path("s.xml") + " --spp 1099511627776 --time-limit 1 -o " + path("long.exr"), &log), 0)
      << log;
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(read_image(path("long.exr")).attributes, info));
  EXPECT_GE(info.samples, 1);
  // A 0-byte mesh is left out with a warning naming it; the rest of the scene renders.
  write_text(path("empty.obj"), "");
  const std::string empty = R"(<shape type="obj"><string name="filename" value="empty.obj"/></shape>
  <shape type="sphere"/><emitter type="point"><point name="position" x="0" y="3" z="-3"/></emitter>)";
  write_text(path("empty.xml"), scene_xml(8, 8, "0,0,-4", "0,0,0", "0,1,0", 40, empty));
  ASSERT_EQ(run_command(render + path("empty.xml") + " --spp 1 -o " + path("e.exr"), &log), 0) << log;
  EXPECT_NE(log.find("empty.obj' has no triangles: the shape is left out"), std::string::npos) << log;
}

// A shell snippet that starts `command` in the background as $pid and waits until it catches
// SIGTERM (its handler installed: a signal before that, while the dynamic loader maps
// OpenImageIO's libraries, would find no handler yet).
std::string start_and_wait_for_handler(const std::string& command) {
  return "set -m; " + command + " & pid=$!; for i in $(seq 1 4000); do "
         "cgt=$(awk \"/SigCgt/{print \\$2}\" /proc/$pid/status 2>/dev/null); "
         "[ -n \"$cgt\" ] && (( 0x$cgt & 0x4000 )) && break; sleep 0.005; done; ";
}

// SIGTERM or SIGINT (what Slurm sends) stops the render at the next whole-sample boundary and
// writes the part it has, atomically, with its true range, then exits 128 + the signal; the
// part is bit for bit a render of that many samples.
TEST_F(RenderCliTest, SignalWritesTheWholeSamplesDoneAndExitsNonZero) {
  for (const char* signal : {"TERM", "INT"}) {
    SCOPED_TRACE(signal);
    const std::string out = path(std::string("part-") + signal + ".exr");
    const std::string script = start_and_wait_for_handler(bin_path("render") + " " + path("s.xml") +
                                                          " --spp 100000000 -q -o " + out) +
                               "sleep 0.3; kill -" + signal + " $pid; wait $pid; echo status $?";
    std::string log;
    run_command("bash -c '" + script + "'", &log);
    const std::string status = std::string("status ") + (signal == std::string("TERM") ? "143" : "130");
    EXPECT_NE(log.find(status), std::string::npos) << log;
    EXPECT_NE(log.find("render: stopped by SIG"), std::string::npos) << log;
    ASSERT_TRUE(std::filesystem::exists(out)) << log;
    const Image part = read_image(out);
    PartialRenderInfo info;
    ASSERT_TRUE(load_partial_info(part.attributes, info));
    ASSERT_GE(info.samples, 1);
    ASSERT_EQ(info.ranges.size(), 1u);
    EXPECT_EQ(info.ranges[0].begin, 0);
    EXPECT_EQ(info.ranges[0].end, info.samples);
    ASSERT_EQ(render("--spp " + std::to_string(info.samples) + " -q -o " + path("same.exr"), &log), 0) << log;
    EXPECT_EQ(read_image(path("same.exr")).pixels, part.pixels);
  }
}

// A second signal aborts at once: no output and no temporary file are left. (If the first
// signal's part was already written when the second came, the attempt proves nothing: retried.)
TEST_F(RenderCliTest, SecondSignalAbortsAtOnce) {
  write_text(path("big.xml"), scene_xml(320, 240, "0,0,-4", "0,0,0", "0,1,0", 40,
                                        R"(<shape type="sphere"/><emitter type="constant"/>)"));
  bool aborted = false;
  for (int attempt = 0; attempt < 3 && !aborted; ++attempt) {
    std::filesystem::create_directories(path("out"));
    const std::string script = start_and_wait_for_handler(bin_path("render") + " " + path("big.xml") +
                                                          " --spp 100000000 -q -o " + path("out/x.exr")) +
                               "sleep 1; kill -TERM $pid; sleep 0.01; kill -TERM $pid; wait $pid; echo status $?";
    std::string log;
    run_command("bash -c '" + script + "'", &log);
    EXPECT_NE(log.find("status 143"), std::string::npos) << log;
    aborted = std::filesystem::is_empty(path("out"));
    std::filesystem::remove_all(path("out"));
  }
  EXPECT_TRUE(aborted) << "the second signal never found the render still running";
}

// --checkpoint rewrites the part and its exact state atomically; a task killed
// with SIGKILL, again and again and at any moment (checkpoints at every pass, so many kills land
// inside a checkpoint's write), resumes from the last whole state, and the finished part is bit
// for bit the uninterrupted render. The state goes when the range is done.
TEST_F(RenderCliTest, CheckpointSurvivesSigkillAndResumesBitForBit) {
  write_text(path("box.xml"), scene_xml(48, 36, "0,0,-4", "0,0,0", "0,1,0", 40,
                                        R"(<shape type="sphere"/><emitter type="constant"/>)"));
  const std::string common = bin_path("render") + " " + path("box.xml") + " --spp 12000 -q --seed 5 ";
  std::string log;
  ASSERT_EQ(run_command(common + "-o " + path("reference.exr"), &log), 0) << log;
  const std::string resumable = common + "--checkpoint 0.001 -o " + path("part.exr");
  int resumed = 0;
  for (int kill = 0; kill < 6; ++kill) {
    const std::string script = start_and_wait_for_handler(resumable) +
                               "sleep 0." + std::to_string(2 + 3 * kill) + "; kill -KILL $pid; wait $pid; echo status $?";
    run_command("bash -c '" + script + "'", &log);
    if (log.find("resuming") != std::string::npos) ++resumed;
    if (!std::filesystem::exists(path("part.exr.state"))) break;  // it finished before the kill
  }
  EXPECT_GE(resumed, 2) << "the kills never interrupted a checkpointed render";
  ASSERT_EQ(run_command(resumable, &log), 0) << log;
  EXPECT_FALSE(std::filesystem::exists(path("part.exr.state")));
  const Image part = read_image(path("part.exr")), reference = read_image(path("reference.exr"));
  EXPECT_EQ(part.pixels, reference.pixels);
  PartialRenderInfo info;
  ASSERT_TRUE(load_partial_info(part.attributes, info));
  EXPECT_EQ(format_ranges(info.ranges), "0-12000");
  for (const auto& entry : std::filesystem::directory_iterator(dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
}

// A state is resumed only by the render it belongs to, and a damaged one is refused in one line.
TEST_F(RenderCliTest, CheckpointStateOfAnotherRenderIsRefused) {
  const std::string out = " -q --checkpoint 0.001 -o " + path("p.exr");
  std::string log;
  const std::string script = start_and_wait_for_handler(bin_path("render") + " " + path("s.xml") +
                                                        " --spp 100000000 --seed 1" + out) +
                             "sleep 0.5; kill -TERM $pid; wait $pid";
  run_command("bash -c '" + script + "'", &log);
  ASSERT_TRUE(std::filesystem::exists(path("p.exr.state"))) << log;
  EXPECT_NE(render("--spp 100000000 --seed 2" + out, &log), 0);
  EXPECT_NE(log.find("a state of another render"), std::string::npos) << log;
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 1) << log;
  std::ifstream in(path("p.exr.state"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  std::ofstream(path("p.exr.state"), std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 8);
  EXPECT_NE(render("--spp 100000000 --seed 1" + out, &log), 0);
  EXPECT_NE(log.find("truncated"), std::string::npos) << log;
}

}  // namespace
}  // namespace darkroom::testing
