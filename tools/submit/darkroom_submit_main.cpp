// darkroom-submit: one render split into sample ranges, run as a Slurm job array or through GNU
// parallel, merged when done; --resume renders only what is missing, --status says where it is.
// Options are parsed here; the plan, the scan of the parts and the backends are in this folder.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "common/error.h"
#include "common/version.h"
#include "renderer/render.h"
#include "renderer/scene/scene_parser.h"
#include "tools/submit/part_scan.h"
#include "tools/submit/submit_backends.h"
#include "tools/submit/submit_plan.h"

namespace {
using namespace darkroom;
using namespace darkroom::submit;
namespace fs = std::filesystem;

enum class Backend { Parallel, Slurm };

struct Args {
  std::string scene, outdir, output, resume_dir, status_dir, merge_dir;
  std::vector<std::string> defines;
  std::int64_t total = 0;
  int parts = 0;
  std::uint32_t seed = 0;
  std::string render_program;
  double checkpoint = 0, time_limit = 0;
  int threads = 0, max_depth = -2;
  std::string sampler, strategy;  // render --sampler / --strategy; empty: render's default
  // render --aov: the features denoise regresses on (docs/denoise.md); "none" for no AOVs.
  std::string aov = "albedo,normal";
  bool dry_run = false;
  Backend backend = Backend::Parallel;
  std::vector<std::string> backend_args;  // everything after --slurm / --parallel
};

std::string absolute(const std::string& path) {
  return fs::absolute(path).lexically_normal().string();
}

// The program's own folder: render and exrmerge are built beside it (build/bin).
std::string self_path() {
  std::error_code error;
  fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) fail("cannot find this program's path (/proc/self/exe): {}", error.message());
  return self.string();
}

Scene load_plan_scene(const Plan& plan) {
  std::map<std::string, std::string> defines;
  for (const std::string& item : plan.defines) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) fail("-D {}: expected name=value", item);
    defines[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return load_scene(plan.scene, defines);
}

std::string current_scene_hash(const Plan& plan) { return load_plan_scene(plan).hash; }

std::string describe(SampleRange r) { return fmt::format("[{}, {})", r.begin, r.end); }

// Merges the valid parts into the plan's output; a range still missing is an error naming it.
int merge(const std::string& dir, const std::string& output_override) {
  const Plan plan = read_plan(dir);
  const std::string output = output_override.empty() ? plan.output : absolute(output_override);
  const Coverage coverage = scan_parts(dir, plan, current_scene_hash(plan));
  for (const ScannedPart& p : coverage.invalid)
    std::fprintf(stderr, "darkroom-submit: warning: left out %s: %s\n", p.file.c_str(),
                 p.why_invalid.c_str());
  std::vector<SampleRange> todo = coverage.todo();
  if (!todo.empty())
    fail("{}: samples {} have no valid part yet ({} of {} done): darkroom-submit --resume {}", dir,
         format_ranges(todo), coverage.done_samples(), plan.total, dir);
  std::vector<std::string> argv{plan.exrmerge_program};
  for (const ScannedPart& p : coverage.valid) argv.push_back(p.file);
  argv.insert(argv.end(), {"-o", output});
  const int status = run_program(argv);
  std::error_code ignored;  // the tasks' liveness markers have served once the parts are merged
  for (const ScannedPart& p : coverage.valid) fs::remove(p.file + ".running", ignored);
  if (status == 0)
    std::printf("darkroom-submit: merged %zu parts, samples [0, %lld), into %s\n",
                coverage.valid.size(), (long long)plan.total, output.c_str());
  return status;
}

// Submits (or runs) round `round` of dir, then the merge.
int launch(const Args& args, const std::string& dir, int round, std::size_t tasks) {
  const std::string self = self_path();
  const std::string task_script = write_task_script(dir, round, read_plan(dir));
  if (args.backend == Backend::Slurm) {
    const SlurmSubmission jobs =
        submit_slurm(self, task_script, dir, round, tasks, args.backend_args, args.dry_run);
    if (!args.dry_run)
      std::printf(
          "darkroom-submit: round %d: %zu tasks in Slurm array job %s, merge job %s "
          "(afterany); darkroom-submit --status %s\n",
          round, tasks, jobs.array_job.c_str(), jobs.merge_job.c_str(), dir.c_str());
    return 0;
  }
  const int failed = run_parallel(task_script, dir, round, tasks, args.backend_args, args.dry_run);
  if (args.dry_run) return 0;
  if (failed != 0)
    std::fprintf(stderr, "darkroom-submit: warning: GNU parallel reports %d failed tasks (%s)\n",
                 failed, (fs::path(dir) / fmt::format("round-{}.joblog", round)).c_str());
  return merge(dir, {});  // the plan's output (--resume -o has updated it)
}

int plan_and_launch(const Args& args) {
  if (args.scene.empty()) fail("a SCENE (or --resume DIR, --status DIR) is required");
  if (args.output.empty()) fail("-o OUT.exr is required: where the merged image goes");
  if (args.total < 1)
    fail("--spp {}: the total number of samples per pixel must be >= 1", args.total);
  if (args.parts < 1 || args.parts > args.total)
    fail("--parts {}: must be between 1 and --spp ({})", args.parts, args.total);
  Plan plan;
  plan.scene = absolute(args.scene);
  plan.defines = args.defines;
  plan.total = args.total;
  plan.parts = args.parts;
  plan.seed = args.seed;
  plan.output = absolute(args.output);
  const fs::path bin = fs::path(self_path()).parent_path();
  plan.render_program =
      args.render_program.empty() ? (bin / "render").string() : absolute(args.render_program);
  plan.exrmerge_program = (bin / "exrmerge").string();
  if (args.checkpoint > 0)
    plan.render_args.insert(plan.render_args.end(),
                            {"--checkpoint", fmt::format("{}", args.checkpoint)});
  if (args.time_limit > 0)
    plan.render_args.insert(plan.render_args.end(),
                            {"--time-limit", fmt::format("{}", args.time_limit)});
  if (args.threads > 0)
    plan.render_args.insert(plan.render_args.end(), {"--threads", std::to_string(args.threads)});
  if (args.max_depth != -2)
    plan.render_args.insert(plan.render_args.end(),
                            {"--max-depth", std::to_string(args.max_depth)});
  if (!args.sampler.empty()) {
    if (!parse_sampler_name(args.sampler))
      fail("--sampler {}: must be sobol or independent", args.sampler);
    plan.render_args.insert(plan.render_args.end(), {"--sampler", args.sampler});
  }
  if (!args.strategy.empty())
    plan.render_args.insert(plan.render_args.end(), {"--strategy", args.strategy});
  if (args.aov != "none") {
    for (std::size_t start = 0; start <= args.aov.size();) {
      const std::size_t comma = std::min(args.aov.find(',', start), args.aov.size());
      const std::string item = args.aov.substr(start, comma - start);
      if (item != "albedo" && item != "normal")
        fail("--aov {}: '{}' is not albedo or normal (or --aov none)", args.aov, item);
      start = comma + 1;
    }
    plan.render_args.insert(plan.render_args.end(), {"--aov", args.aov});
  }
  // Loading the scene here finds its errors (and an option every task would refuse) once, not
  // in every task, and gives the hash.
  const Scene scene = load_plan_scene(plan);
  if (args.max_depth != -2) check_max_depth_option(args.max_depth, scene);
  if (!args.strategy.empty()) check_strategy_option(args.strategy, scene);
  plan.scene_hash = scene.hash;

  std::string dir = args.outdir;
  if (dir.empty())
    dir = (fs::path(plan.output).parent_path() / (fs::path(plan.output).stem().string() + ".parts"))
              .string();
  dir = absolute(dir);
  fs::create_directories(dir);
  if (has_plan(dir))
    fail("--outdir {} already holds a plan: darkroom-submit --resume {} (or another --outdir)", dir,
         dir);
  write_plan(dir, plan);
  const std::vector<SampleRange> ranges = split_evenly({0, plan.total}, plan.parts);
  write_round(dir, 1, ranges);
  std::printf("darkroom-submit: planned %d ranges of samples [0, %lld) in %s\n", plan.parts,
              (long long)plan.total, dir.c_str());
  return launch(args, dir, 1, ranges.size());
}

// Parts of another scene (and orphan states) are moved to DIR/invalid/, so that a new task of
// the same range neither trips over their checkpoint state nor overwrites them unseen.
void set_aside(const std::string& dir, const Coverage& coverage) {
  const fs::path aside = fs::path(dir) / "invalid";
  for (const ScannedPart& p : coverage.invalid) {
    fs::create_directories(aside);
    for (const std::string& file : {p.file, p.file + ".state"}) {
      if (!fs::exists(file)) continue;
      fs::rename(file, aside / fs::path(file).filename());
    }
    std::fprintf(stderr, "darkroom-submit: moved %s to %s: %s\n", p.file.c_str(), aside.c_str(),
                 p.why_invalid.c_str());
  }
}

int resume(const Args& args) {
  const std::string dir = absolute(args.resume_dir);
  Plan plan = read_plan(dir);
  for (const RunningTask& task : running_tasks(dir))
    fail("{}: {} is still queued or running; wait for it (or cancel it) before --resume", dir,
         task.what);
  const std::string hash = current_scene_hash(plan);
  if (hash != plan.scene_hash)
    std::fprintf(stderr,
                 "darkroom-submit: warning: the scene changed since it was planned (hash %s, now "
                 "%s): parts of the old scene are rendered again\n",
                 plan.scene_hash.c_str(), hash.c_str());
  if (!args.output.empty() && absolute(args.output) != plan.output) {
    plan.output = absolute(args.output);  // the merge job reads it from the plan
    write_plan(dir, plan);
  }
  const Coverage coverage = scan_parts(dir, plan, hash);
  if (!args.dry_run) set_aside(dir, coverage);
  const std::vector<SampleRange> todo = coverage.todo();
  if (todo.empty()) {
    std::printf("darkroom-submit: every sample of [0, %lld) has a valid part; merging\n",
                (long long)plan.total);
    return args.dry_run ? 0 : merge(dir, {});  // nothing to wait for: no job needed
  }
  const int round = latest_round(dir) + 1;
  write_round(dir, round, todo);
  std::printf(
      "darkroom-submit: round %d renders %zu ranges: %s (%zu to continue from a checkpoint)\n",
      round, todo.size(), format_ranges(todo).c_str(), coverage.resume.size());
  return launch(args, dir, round, todo.size());
}

int status(const std::string& dir_arg) {
  const std::string dir = absolute(dir_arg);
  const Plan plan = read_plan(dir);
  const std::vector<RunningTask> running = running_tasks(dir);
  const Coverage coverage = scan_parts(dir, plan, current_scene_hash(plan));
  std::printf("plan %s: %s, samples [0, %lld) in %d parts, seed %u, output %s\n", dir.c_str(),
              plan.scene.c_str(), (long long)plan.total, plan.parts, plan.seed,
              plan.output.c_str());
  auto running_on = [&](SampleRange r) -> std::string {
    for (const RunningTask& t : running)
      if (t.range.count() > 0 && t.range.begin < r.end && r.begin < t.range.end) return t.what;
    return {};
  };
  std::size_t n_running = 0, n_missing = 0;
  for (const ScannedPart& p : coverage.valid) {
    const bool whole = p.held.end == p.named.end;
    std::printf(
        "done     %-20s %s%s\n", describe(p.held).c_str(), fs::path(p.file).filename().c_str(),
        whole ? ""
              : fmt::format(" (of {}{})", describe(p.named), p.has_state ? ", checkpoint" : "")
                    .c_str());
  }
  for (const SampleRange& r : coverage.todo()) {
    const std::string who = running_on(r);
    const bool partial =
        std::find(coverage.resume.begin(), coverage.resume.end(), r) != coverage.resume.end();
    std::printf("%s %-20s %s\n",
                !who.empty() ? "running "
                : partial    ? "partial "
                             : "missing ",
                describe(r).c_str(),
                !who.empty() ? who.c_str()
                : partial    ? "continues from its checkpoint"
                             : "");
    (who.empty() ? n_missing : n_running) += 1;
  }
  for (const ScannedPart& p : coverage.invalid)
    std::printf("invalid  %-20s %s: %s\n", describe(p.named).c_str(),
                fs::path(p.file).filename().c_str(), p.why_invalid.c_str());
  for (const RunningTask& t : running)
    if (t.range.count() == 0) std::printf("queued   %s\n", t.what.c_str());
  std::printf(
      "%lld of %lld samples done (%zu parts), %zu ranges running, %zu missing or partial%s\n",
      (long long)coverage.done_samples(), (long long)plan.total, coverage.valid.size(), n_running,
      n_missing,
      fs::exists(plan.output) ? fmt::format("; merged image {}", plan.output).c_str() : "");
  return 0;
}

int run(int argc, char** argv) {
  Args args;
  // --slurm / --parallel take every argument after them: sbatch's or parallel's own options.
  std::vector<std::string> ours{argv[0]};
  bool backend_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (!backend_given && (a == "--slurm" || a == "--parallel")) {
      backend_given = true;
      args.backend = a == "--slurm" ? Backend::Slurm : Backend::Parallel;
      continue;
    }
    (backend_given ? args.backend_args : ours).push_back(a);
  }
  CLI::App app{
      "darkroom-submit: a render split into sample ranges over Slurm or GNU parallel, merged"};
  app.set_version_flag("--version", fmt::format("Darkroom darkroom-submit {}", kVersion));
  app.footer(
      "--slurm [SBATCH-OPTIONS...] or --parallel [PARALLEL-OPTIONS...] comes last: what follows it "
      "goes to sbatch (both jobs) or to GNU parallel (--sshlogin, --jobs, --retries ...). Default: "
      "GNU parallel on this machine.");
  app.add_option("scene", args.scene, "Scene file, as render reads it");
  app.add_option("--spp", args.total, "Total samples per pixel: the plan covers [0, spp)");
  app.add_option("--parts", args.parts, "Number of ranges (tasks)");
  app.add_option("-D", args.defines, "Scene parameter name=value for render (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--seed", args.seed, "render --seed");
  app.add_option("--outdir", args.outdir,
                 "Folder of the plan and the parts (default: OUT.parts beside -o)");
  app.add_option("-o,--output", args.output, "Merged image");
  app.add_option("--checkpoint", args.checkpoint, "render --checkpoint SECONDS for every task");
  app.add_option("--time-limit", args.time_limit, "render --time-limit SECONDS for every task");
  app.add_option("--threads", args.threads, "render --threads for every task");
  app.add_option("--max-depth", args.max_depth, "render --max-depth for every task");
  app.add_option("--sampler", args.sampler, "render --sampler (sobol|independent) for every task");
  app.add_option("--strategy", args.strategy, "render --strategy (mis|bsdf|light) for every task");
  app.add_option("--aov", args.aov,
                 "render --aov for every task: albedo,normal (what denoise regresses on), albedo, "
                 "normal or none")
      ->capture_default_str();
  app.add_option("--render", args.render_program,
                 "The render program (default: the one beside darkroom-submit)");
  app.add_option("--resume", args.resume_dir,
                 "Render only the ranges of DIR without a valid part, then merge");
  app.add_option("--status", args.status_dir, "Print DIR's done, running and missing ranges");
  app.add_option("--merge", args.merge_dir,
                 "Merge DIR's parts into the plan's output (or -o); what the merge job runs");
  app.add_flag("--dry-run", args.dry_run,
               "Write the plan, print the sbatch or parallel command, submit nothing");
  std::vector<const char*> c_args;
  for (const std::string& a : ours) c_args.push_back(a.c_str());
  try {
    app.parse(int(c_args.size()), c_args.data());
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "darkroom-submit: error: %s (see --help)\n", e.what());
    return 2;
  }
  if (!args.status_dir.empty()) return status(args.status_dir);
  if (!args.merge_dir.empty()) return merge(absolute(args.merge_dir), args.output);
  if (!args.resume_dir.empty()) return resume(args);
  return plan_and_launch(args);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "darkroom-submit: error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "darkroom-submit: error: unknown failure\n");
  }
  return 1;
}
