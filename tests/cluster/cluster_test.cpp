// The cluster workflow end to end. darkroom-submit on a one-node Slurm cluster
// brought up for the test (tools/slurm_local.sh) with tasks killed by SIGKILL; a kill inside a
// checkpoint's write; GNU parallel retrying a task that fails once; any partition of [0, TOTAL)
// merging to the same image. Every test in its own folder; Slurm tests skip only where Slurm is
// not installed.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "common/image_io.h"
#include "tests/cluster/cluster_test_util.h"

namespace darkroom::testing {
namespace {
namespace fs = std::filesystem;

const std::string kSubmit = bin_path("darkroom-submit");

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << "in: " << (text)

// Whether process pid has a handler for SIGTERM (its SigCgt mask in /proc).
bool catches_sigterm(long pid) {
  std::ifstream status(fmt::format("/proc/{}/status", pid));
  for (std::string line; std::getline(status, line);)
    if (line.starts_with("SigCgt:"))
      return (std::stoull(line.substr(7), nullptr, 16) >> (SIGTERM - 1)) & 1;
  return false;
}

class ClusterTest : public TempDirTest {
 protected:
  // A single-process render of samples [0, spp) at res x res, the merge's reference.
  Image reference(int res, int spp) {
    const std::string out = path(fmt::format("reference-{}-{}.exr", res, spp));
    std::string log;
    EXPECT_EQ(run_command(fmt::format("{} {} -D res={} --spp {} --seed 0 -q -o {}",
                                      bin_path("render"), kCornellBox, res, spp, out),
                          &log),
              0)
        << log;
    return read_image(out);
  }
};

// 16 array tasks, two of them killed with SIGKILL while rendering (one after its first
// checkpoint, one before it wrote anything): the merge job refuses, --resume submits exactly those
// two ranges (the first continues from its checkpoint), the other parts are left alone, and the
// merge equals one process rendering all the samples.
TEST_F(ClusterTest, SlurmArrayKilledTasksAreResumedAlone) {
  LocalSlurm slurm;
  const std::string why = slurm.up();
  if (slurm.not_installed()) GTEST_SKIP() << "Slurm is not installed here: " << why;
  ASSERT_EQ(why, "") << "the local Slurm cluster did not come up";

  const int res = 96, total = 512, parts = 16;  // 32 samples per task, ~0.4 s each
  const std::string dir = path("parts"), out = path("out.exr");
  std::string log;
  ASSERT_EQ(
      run_command(fmt::format("{} {} -D res={} --spp {} --parts {} --threads 1 --checkpoint 0.05 "
                              "--outdir {} -o {} --slurm",
                              kSubmit, kCornellBox, res, total, parts, dir, out),
                  &log),
      0)
      << log;
  EXPECT_CONTAINS(log, "round 1: 16 tasks in Slurm array job");
  std::string array_job;  // DIR/slurm-jobs: "round array-job merge-job"
  std::istringstream(read_text(dir + "/slurm-jobs")) >> array_job >> array_job;

  // Task 2 ([64, 96)) dies after its first checkpoint, task 9 ([288, 320)) as soon as it runs:
  // before its first checkpoint, or (render starts in ~0.1 s and checkpoints every 0.05 s) just
  // after it; both must resume right, and the test checks whichever happened. A task must
  // outlive the kill's latency under load: at 64² a task took ~0.2 s and task 2 once finished
  // first. scancel's exit status is not checked (it may report "already completing" for a task
  // it just killed); round 2's ranges below prove the kills.
  const std::string part2 = dir + "/part_064-096.exr", part9 = dir + "/part_288-320.exr";
  ASSERT_TRUE(poll_until(
      120, [&] { return fs::exists(part2); }, std::chrono::milliseconds(5)))
      << "task 2 never checkpointed";
  run_command(fmt::format("scancel --signal=KILL --full {}_2", array_job),
              &log);  // exit: see below
  ASSERT_TRUE(poll_until(
      120, [&] { return fs::exists(part9 + ".running"); }, std::chrono::milliseconds(5)))
      << "task 9 never started";
  run_command(fmt::format("scancel --signal=KILL --full {}_9", array_job),
              &log);  // exit: see below
  ASSERT_TRUE(slurm.wait_idle(180)) << "the array and its merge job did not finish";
  EXPECT_CONTAINS(read_text(dir + "/logs/round-1-merge.log"), "have no valid part yet");
  EXPECT_FALSE(fs::exists(out));

  const bool task9_checkpointed = fs::exists(part9);
  ASSERT_EQ(run_command(fmt::format("{} --status {}", kSubmit, dir), &log), 0) << log;
  EXPECT_CONTAINS(log, "partial  [64, 96)");
  EXPECT_CONTAINS(log, task9_checkpointed ? "partial  [288, 320)" : "missing  [288, 320)");
  EXPECT_CONTAINS(log, "0 ranges running, 2 missing or partial");

  std::map<std::string, fs::file_time_type> untouched;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.starts_with("part_") && name.ends_with(".exr") && e.path() != part2 &&
        e.path() != part9)
      untouched[e.path().string()] = e.last_write_time();
  }
  EXPECT_EQ(untouched.size(), 14u) << "the 14 tasks not killed wrote their parts";

  ASSERT_EQ(run_command(fmt::format("{} --resume {} --slurm", kSubmit, dir), &log), 0) << log;
  EXPECT_EQ(read_text(dir + "/round-2.ranges"), "64 96\n288 320\n")
      << "resume renders only the killed ranges";
  EXPECT_CONTAINS(log, task9_checkpointed ? "(2 to continue from a checkpoint)"
                                          : "(1 to continue from a checkpoint)");
  ASSERT_TRUE(slurm.wait_idle(120)) << "the resumed round did not finish";
  EXPECT_CONTAINS(read_text(dir + "/logs/round-2-task-0.log"), "resuming");
  EXPECT_CONTAINS(read_text(dir + "/logs/round-2-merge.log"), "merged 16 parts, samples [0, 512)");
  for (const auto& [file, time] : untouched)
    EXPECT_EQ(fs::last_write_time(file), time) << file << " was rendered again";

  ASSERT_TRUE(fs::exists(out));
  const double difference = max_relative_rgb_difference(read_image(out), reference(res, total));
  EXPECT_LE(difference, 1e-5);
  std::printf("merged 16 Slurm parts against one process: max relative difference %.3g\n",
              difference);
}

// Slurm's warning signal goes to the batch shell (--signal=B:TERM@60), which is render itself (the
// task script execs it): render writes the whole samples it has, and --resume turns the rest of
// that range into a new range. Sent here at once with scancel --batch instead of waiting for a
// time limit.
TEST_F(ClusterTest, SlurmWarningSignalKeepsTheSamplesDone) {
  LocalSlurm slurm;
  const std::string why = slurm.up();
  if (slurm.not_installed()) GTEST_SKIP() << "Slurm is not installed here: " << why;
  ASSERT_EQ(why, "") << "the local Slurm cluster did not come up";

  const int res = 64, total = 512;
  const std::string dir = path("parts"), out = path("out.exr");
  std::string log;
  ASSERT_EQ(
      run_command(
          fmt::format("{} {} -D res={} --spp {} --parts 4 --threads 1 --outdir {} -o {} --slurm",
                      kSubmit, kCornellBox, res, total, dir, out),
          &log),
      0)
      << log;
  std::string array_job;
  std::istringstream(read_text(dir + "/slurm-jobs")) >> array_job >> array_job;
  const std::string part1 = dir + "/part_128-256.exr";
  // Signalled once render's own handler is in place (before, SIGTERM kills at once, by design).
  ASSERT_TRUE(poll_until(
      120,
      [&] {
        long pid = 0;
        std::string host;
        return (std::ifstream(part1 + ".running") >> host >> pid) && catches_sigterm(pid);
      },
      std::chrono::milliseconds(5)))
      << "task 1's render never started";
  // Not checked: scancel may answer "already completing" (exit 229) when render, signalled, writes
  // its part and exits before scancel's own reply; the task's log below is the proof.
  run_command(fmt::format("scancel --signal=TERM --batch {}_1", array_job), &log);
  ASSERT_TRUE(slurm.wait_idle(180));
  EXPECT_CONTAINS(read_text(dir + "/logs/round-1-task-1.log"),
                  "render: stopped by SIGTERM: wrote " + part1);
  ASSERT_TRUE(fs::exists(part1)) << "the signalled task lost its samples";

  ASSERT_EQ(run_command(fmt::format("{} --resume {} --slurm", kSubmit, dir), &log), 0) << log;
  long long begin = 0, end = 0;
  ASSERT_EQ(std::sscanf(read_text(dir + "/round-2.ranges").c_str(), "%lld %lld", &begin, &end), 2);
  EXPECT_GT(begin, 128) << "the samples done before the signal are kept";
  EXPECT_EQ(end, 256);
  EXPECT_EQ(read_text(dir + "/round-2.ranges"), fmt::format("{} 256\n", begin))
      << "one new range, the rest";
  ASSERT_TRUE(slurm.wait_idle(120));
  EXPECT_CONTAINS(read_text(dir + "/logs/round-2-merge.log"), "merged 5 parts, samples [0, 512)");
  ASSERT_TRUE(fs::exists(out));
  EXPECT_LE(max_relative_rgb_difference(read_image(out), reference(res, total)), 1e-5);
}

// A task killed (SIGKILL) while it writes its checkpoint state leaves the previous checkpoint
// whole: run again, it continues from there, and the part is bit for bit the uninterrupted one.
TEST_F(ClusterTest, KillDuringCheckpointWriteKeepsThePreviousCheckpoint) {
  const std::string dir = path("parts");
  std::string log;
  ASSERT_EQ(
      run_command(fmt::format("{} {} -D res=128 --spp 48 --parts 1 --threads 1 --checkpoint 0.001 "
                              "--outdir {} -o {} --dry-run",
                              kSubmit, kCornellBox, dir, path("out.exr")),
                  &log),
      0)
      << log;
  const std::string part = dir + "/part_00-48.exr";
  // A rewrite, not the first write: there is a previous checkpoint to keep.
  auto state_being_written = [&] {
    if (!fs::exists(part + ".state")) return false;
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
      if (e.path().filename().string().starts_with("part_00-48.exr.state.tmp-")) return true;
    return false;
  };
  bool hit = false;
  int tries = 0;
  while (tries < 20 && !hit) {
    ++tries;
    const pid_t task = start_program({dir + "/round-1.task.sh", "0"}, path("task.log"));
    ASSERT_GT(task, 0);
    const std::string alive = "/proc/" + std::to_string(task) + "/exe";
    const bool seen = poll_until(
        60, [&] { return state_being_written() || !fs::exists(alive); },
        std::chrono::milliseconds(0));
    kill(task, SIGKILL);
    wait_program(task);
    hit = seen && state_being_written();  // the temporary state outlived the kill: it was mid-write
  }
  ASSERT_TRUE(hit) << "no kill landed inside a checkpoint write in 20 tries";
  std::printf("killed inside a checkpoint write at try %d\n", tries);
  ASSERT_TRUE(fs::exists(part + ".state")) << "the previous checkpoint is gone";

  ASSERT_EQ(run_command(dir + "/round-1.task.sh 0", &log), 0) << log;
  EXPECT_CONTAINS(log, "resuming " + part + " from its checkpoint");
  EXPECT_FALSE(fs::exists(part + ".state")) << "a finished render removes its state";

  const std::string whole = path("uninterrupted.exr");
  ASSERT_EQ(run_command(fmt::format("{} {} -D res=128 --spp 48 --seed 0 --threads 2 --aov albedo,normal -q -o {}",
                                    bin_path("render"), kCornellBox, whole),
                        &log),
            0)
      << log;
  ReadOptions every_channel;
  every_channel.all_channels = true;
  const Image resumed = read_image(part, every_channel),
              expected = read_image(whole, every_channel);
  ASSERT_EQ(resumed.channel_names, expected.channel_names);
  EXPECT_TRUE(std::equal(resumed.pixels.begin(), resumed.pixels.end(), expected.pixels.begin()))
      << "resumed from the checkpoint kept through the kill, not bit for bit the uninterrupted "
         "render";
}

// The same kind of plan through GNU parallel, one task failing once: --retries runs it again and
// the merge is the single-process image.
TEST_F(ClusterTest, ParallelRetriesATaskThatFailsOnce) {
  const std::string wrapper = path("flaky-render"), attempts = path("attempts"),
                    failed = path("failed-once");
  std::ofstream(wrapper) << fmt::format(
      "#!/bin/sh\necho \"$*\" >> {0}\n"
      "case \" $* \" in *\" --sample-offset 24 \"*) if [ ! -e {1} ]; then : > {1}; exit 3; fi;; "
      "esac\n"
      "exec {2} \"$@\"\n",
      attempts, failed, bin_path("render"));
  fs::permissions(wrapper, fs::perms::owner_all);
  const std::string dir = path("parts"), out = path("out.exr");
  std::string log;
  ASSERT_EQ(
      run_command(
          fmt::format("{} {} -D res=32 --spp 64 --parts 8 --threads 1 --render {} --outdir {} "
                      "-o {} --parallel --jobs 2",
                      kSubmit, kCornellBox, wrapper, dir, out),
          &log),
      0)
      << log;
  EXPECT_TRUE(fs::exists(failed));
  const std::string tries = read_text(attempts);
  EXPECT_EQ(std::count(tries.begin(), tries.end(), '\n'), 9) << tries;
  std::size_t retried = 0;
  for (std::size_t at = 0; (at = tries.find("--sample-offset 24 ", at)) != std::string::npos; ++at)
    ++retried;
  EXPECT_EQ(retried, 2u) << "the failing task ran twice";
  const std::string joblog = read_text(dir + "/round-1.joblog");
  EXPECT_EQ(std::count(joblog.begin(), joblog.end(), '\n'), 9)
      << joblog;  // header + 8 tasks, all done
  EXPECT_CONTAINS(log, "merged 8 parts, samples [0, 64)");
  EXPECT_LE(max_relative_rgb_difference(read_image(out), reference(32, 64)), 1e-5);
}

// Any partition of [0, TOTAL) into contiguous parts merges to the same image: the single-process
// render, to float rounding.
TEST_F(ClusterTest, AnyPartitionMergesToTheSameImage) {
  const int total = 24;
  std::mt19937 random(13);
  std::vector<std::vector<int>> partitions{{24}, {8, 8, 8}, {1, 5, 18}, {1, 1, 1, 21}};
  std::vector<int> cuts;  // a random one: sizes summing to total
  for (int left = total; left > 0;) {
    const int n = std::min(left, 1 + int(random() % 7));
    cuts.push_back(n);
    left -= n;
  }
  partitions.push_back(cuts);
  const Image whole = reference(32, total);
  int index = 0;
  for (const std::vector<int>& sizes : partitions) {
    std::string files, log;
    int offset = 0;
    for (int n : sizes) {
      const std::string part = path(fmt::format("p{}-{}.exr", index, offset));
      ASSERT_EQ(run_command(
                    fmt::format(
                        "{} {} -D res=32 --spp {} --sample-offset {} --seed 0 --threads 1 -q -o {}",
                        bin_path("render"), kCornellBox, n, offset, part),
                    &log),
                0)
          << log;
      files += " " + part;
      offset += n;
    }
    const std::string merged = path(fmt::format("merged{}.exr", index++));
    ASSERT_EQ(run_command(fmt::format("{} {} -o {}", bin_path("exrmerge"), files, merged), &log), 0)
        << log;
    const double difference = max_relative_rgb_difference(read_image(merged), whole);
    EXPECT_LE(difference, 1e-5) << sizes.size() << " parts";
    std::printf("%zu parts: max relative difference %.3g\n", sizes.size(), difference);
  }
}

// --sampler and --strategy reach every task: the merge carries them and equals one process
// rendering with them.
TEST_F(ClusterTest, SamplerAndStrategyReachEveryTask) {
  const std::string dir = path("parts"), out = path("out.exr"), single = path("single.exr");
  std::string log;
  ASSERT_EQ(run_command(fmt::format("{} {} -D res=16 --spp 8 --parts 2 --threads 1 --sampler "
                                    "independent --strategy light --outdir {} -o {} --parallel",
                                    kSubmit, kCornellBox, dir, out),
                        &log),
            0)
      << log;
  ASSERT_EQ(run_command(fmt::format("{} {} -D res=16 --spp 8 --seed 0 --sampler independent "
                                    "--strategy light -q -o {}",
                                    bin_path("render"), kCornellBox, single),
                        &log),
            0)
      << log;
  const Image merged = read_image(out);
  EXPECT_EQ(std::get<std::string>(merged.attributes.at("darkroom:strategy")), "light");
  EXPECT_EQ(std::get<std::string>(merged.attributes.at("darkroom:sampler")), "independent");
  EXPECT_LE(max_relative_rgb_difference(merged, read_image(single)), 1e-5);
  // Both defaults differ (mis, and the scene's sampler): the options did change the tasks.
  EXPECT_GT(max_relative_rgb_difference(merged, reference(16, 8)), 1e-3);
  // The parts hold the AOVs denoise regresses on by default (--aov albedo,normal).
  ReadOptions every_channel;
  every_channel.all_channels = true;
  const Image all = read_image(out, every_channel);
  EXPECT_GE(all.channel_index("albedo.R"), 0);
  EXPECT_GE(all.channel_index("normal.X"), 0);
}

// What render would refuse in every task is refused once, at submission, before any plan exists:
// --max-depth out of range, or with the direct integrator (which has no depth); --strategy
// likewise; an unknown --sampler or --aov.
TEST_F(ClusterTest, SubmissionRefusesWhatEveryTaskWouldRefuse) {
  const std::string scene = path("direct.xml");
  std::ofstream(scene) << R"(<scene version="3.0.0"><integrator type="direct"/>
  <sensor type="perspective"><film type="hdrfilm"><integer name="width" value="4"/>
    <integer name="height" value="4"/></film></sensor><shape type="sphere"/></scene>)";
  const std::string dir = path("parts");
  struct Refusal {
    std::string scene, option, message;
  };
  const Refusal refusals[] = {
      {scene, "--max-depth 3", "--max-depth 3: the scene's integrator is 'direct'"},
      {kCornellBox, "--max-depth 0", "--max-depth 0: must be -1 or positive"},
      {scene, "--strategy light", "--strategy light: the scene's integrator is 'direct'"},
      {kCornellBox, "--strategy fast", "--strategy fast: must be mis, bsdf or light"},
      {kCornellBox, "--sampler halton", "--sampler halton: must be sobol or independent"},
      {kCornellBox, "--aov depth", "--aov depth: 'depth' is not albedo or normal"},
  };
  for (const Refusal& r : refusals) {
    std::string log;
    EXPECT_NE(run_command(fmt::format("{} {} --spp 8 --parts 2 {} --outdir {} -o {} --dry-run",
                                      kSubmit, r.scene, r.option, dir, path("out.exr")),
                          &log),
              0)
        << r.option;
    EXPECT_CONTAINS(log, r.message);
  }
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace darkroom::testing
