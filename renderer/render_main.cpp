// render: a scene file -> a partial-sample EXR (common/partial_render.h). Options are parsed
// here; everything else is the renderer library.
#include <signal.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>

#include "common/allocator.h"
#include "common/error.h"
#include "common/image_io.h"
#include "common/temp_files.h"
#include "common/version.h"
#include "renderer/bench_embree.h"
#include "renderer/render.h"
#include "renderer/render_state.h"
#include "renderer/scene/scene_parser.h"

namespace {

// SIGINT or SIGTERM (what Slurm sends at a time limit or preemption, before SIGKILL): the first
// asks the render to stop at the next whole-sample boundary and write the samples it has; a second
// aborts at once, removing a half-written output.
std::atomic<bool> stop_requested{false};
volatile sig_atomic_t stop_signal = 0;

extern "C" void on_stop_signal(int signal_number) {
  if (stop_requested.load()) {
    darkroom::remove_temp_files_now();
    ::signal(signal_number, SIG_DFL);
    ::raise(signal_number);
    return;
  }
  stop_signal = signal_number;
  stop_requested.store(true);
}

void install_stop_signals() {
  for (int signal_number : {SIGINT, SIGTERM}) {
    struct sigaction current {};
    // A signal ignored by whoever started us (nohup, a background job) stays ignored.
    if (::sigaction(signal_number, nullptr, &current) != 0 || current.sa_handler == SIG_IGN)
      continue;
    struct sigaction action {};
    action.sa_handler = on_stop_signal;
    sigemptyset(&action.sa_mask);
    ::sigaction(signal_number, &action, nullptr);
  }
}

using namespace darkroom;

std::map<std::string, std::string> parse_defines(const std::vector<std::string>& items) {
  std::map<std::string, std::string> defines;
  for (const std::string& item : items) {
    std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0) fail("-D {}: expected name=value", item);
    defines[item.substr(0, eq)] = item.substr(eq + 1);
  }
  return defines;
}

Window parse_crop(const std::string& text) {
  std::vector<int> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string item = text.substr(start, comma - start);
    try {
      std::size_t used = 0;
      v.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      fail("--crop {}: '{}' is not an integer", text, item);
    }
    start = comma + 1;
  }
  if (v.size() != 4 || v[2] <= v[0] || v[3] <= v[1])
    fail("--crop {}: expected x0,y0,x1,y1 with x1 > x0 and y1 > y0 (x1, y1 exclusive)", text);
  return Window{v[0], v[1], v[2] - v[0], v[3] - v[1]};
}

void print_progress(double fraction, double rate, double left) {
  std::fprintf(stderr, "\r[%-40s] %5.1f%%  %.3g samples/s  %.0fs left   ",
               std::string(std::size_t(40 * std::min(fraction, 1.0)), '#').c_str(), 100 * fraction,
               rate, left);
  std::fflush(stderr);
}

// The command line as parsed; -2 for max_depth: not given.
struct RenderOptions {
  std::string scene_path, output;
  std::vector<std::string> define_items;
  std::int64_t spp = 0, offset = 0;
  std::uint32_t seed = 0;
  int max_depth = -2, threads = 0;
  double time_limit = 0, checkpoint = 0;
  std::string crop, aov, sampler, strategy, light_selection, dialect = "auto";
  bool quiet = false, stats = false, bench = false;
};

void add_options(CLI::App& app, RenderOptions& o) {
  app.add_option("scene", o.scene_path,
                 "Scene file (Mitsuba XML: torrey's 0.6 dialect, Mitsuba 0.5/0.6 or Mitsuba 3)")
      ->required();
  app.add_option("-o,--output", o.output,
                 "Output EXR (float32; written to a temporary file, then renamed)");
  app.add_option("-D", o.define_items,
                 "Scene parameter name=value, overriding <default> (repeatable)")
      ->allow_extra_args(false);  // -D a=1 scene.xml: the scene is not a second -D value
  app.add_option("--spp", o.spp, "Samples per pixel (default: the scene's sampleCount)");
  app.add_option("--sample-offset", o.offset,
                 "Index K of the first sample: this file holds samples [K, K+spp)");
  app.add_option("--seed", o.seed, "Seed: sample j of pixel p depends only on (seed, p, j)");
  app.add_option("--sampler", o.sampler,
                 "sobol (Owen-scrambled Sobol points, the default) or independent (random "
                 "numbers); default: the scene's <sampler> (independent stays independent, "
                 "stratified/ldsampler/multijitter/... become sobol), else sobol. Under sobol the "
                 "moment2 channels (and exrmerge's stderr.*) overestimate the error of the mean: "
                 "they are the per-sample spread, in practice an upper bound, not the error itself")
      ->check(CLI::IsMember({"sobol", "independent"}));
  app.add_option(
      "--strategy", o.strategy,
      "How direct light is estimated: mis (light and BSDF sampling combined by the "
      "power heuristic, the default), bsdf (BSDF sampling only: point, spot and "
      "directional lights are then never found) or light (light sampling only); all three have the "
      "same expectation. Stored as darkroom:strategy; exrmerge refuses to mix them. An "
      "error with the direct integrator (its emitter_samples/bsdf_samples decide)");
  app.add_option("--light-selection", o.light_selection,
                 "How a light sample picks its light: power (half in proportion to power, half "
                 "uniform, the default) or uniform (every light alike, as Mitsuba 3 picks its "
                 "emitters: its noise, which Mitsuba's render tests assume); same expectation")
      ->check(CLI::IsMember({"power", "uniform"}));
  app.add_option("--max-depth", o.max_depth,
                 "Path segments (1 = emitters seen directly, 2 = direct light, -1 = unbounded; "
                 "default: the scene's integrator max_depth; an error with the direct "
                 "integrator)");
  app.add_option("--threads", o.threads,
                 "Worker threads (default: all cores); the output does not depend on it")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-limit", o.time_limit,
                 "Stop after this many seconds at a whole-sample boundary")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--checkpoint", o.checkpoint,
                 "Rewrite the output and its exact state (OUT.state) every this many seconds, "
                 "atomically; run again with the same options, the render continues from the "
                 "state, bit for bit as if never stopped (the state is removed when done)");
  app.add_option("--crop", o.crop, "Render only pixels x0 <= x < x1, y0 <= y < y1 (x0,y0,x1,y1)");
  app.add_option("--aov", o.aov, "Extra channels: albedo, normal or albedo,normal");
  app.add_option("--dialect", o.dialect,
                 "How files of version below 2 are read: auto (torrey's models when the scene has "
                 "one of torrey's marks: <background>, bsdf mirror/blinn*/blinn_microfacet, a "
                 "plastic or phong with 'reflectance'; else Mitsuba 0.5/0.6's), torrey or mitsuba. "
                 "They differ in plastic and phong")
      ->check(CLI::IsMember({"auto", "torrey", "mitsuba"}))
      ->default_str("auto");
  app.add_flag(
      "-q,--quiet", o.quiet,
      "No progress bar (warnings are always printed: a misread scene must never pass silently)");
  app.add_flag("--stats", o.stats,
               "Print load, BVH build and tracing times, paths/s and rays/s to stdout");
  // Hidden (empty group): tools/bench_render.sh's raw Embree throughput on the renderer's rays.
  app.add_flag("--bench-embree", o.bench,
               "Replay --spp samples' rays through Embree alone; no output")
      ->group("");
}

// --aov: a comma-separated list of albedo and normal.
void parse_aovs(const std::string& aov, RenderSettings& settings) {
  for (std::size_t start = 0; !aov.empty() && start <= aov.size();) {
    std::size_t comma = aov.find(',', start);
    if (comma == std::string::npos) comma = aov.size();
    std::string item = aov.substr(start, comma - start);
    if (item == "albedo")
      settings.aov_albedo = true;
    else if (item == "normal")
      settings.aov_normal = true;
    else
      fail("--aov {}: '{}' is not albedo or normal", aov, item);
    start = comma + 1;
  }
}

// The render's settings from the options, checked against the scene.
RenderSettings render_settings(const RenderOptions& o, const CLI::App& app, const Scene& scene) {
  RenderSettings settings;
  settings.spp = o.spp;
  settings.sample_offset = o.offset;
  settings.seed = o.seed;
  if (!o.sampler.empty()) settings.sampler = parse_sampler_name(o.sampler);
  if (app.count("--strategy")) {
    check_strategy_option(o.strategy, scene);
    settings.strategy = *parse_strategy_name(o.strategy);
  }
  if (o.light_selection == "uniform") settings.light_selection = LightSelection::Uniform;
  if (o.max_depth != -2) {
    check_max_depth_option(o.max_depth, scene);
    settings.max_depth = o.max_depth;
  }
  settings.time_limit = o.time_limit;
  if (!o.crop.empty()) settings.crop = parse_crop(o.crop);
  parse_aovs(o.aov, settings);
  return settings;
}

// --bench-embree: the rays of the render replayed through Embree alone, rates to stdout.
void print_embree_bench(const Scene& scene, const RenderSettings& settings) {
  EmbreeBenchResult b =
      bench_embree(scene, settings.spp > 0 ? settings.spp : 1, settings.seed,
                   settings.max_depth.value_or(scene.max_depth), resolve_sampler(settings, scene));
  std::printf(
      "embree_intersect_rays %llu\nembree_intersect_rays_per_s %.4g\nembree_occluded_rays %llu\n"
      "embree_occluded_rays_per_s %.4g\nembree_all_rays_per_s %.4g\n",
      (unsigned long long)b.intersect_rays, b.intersect_per_second,
      (unsigned long long)b.occluded_rays, b.occluded_per_second, b.all_per_second);
}

// --checkpoint: where the state lives, what it must match, and the state resumed from.
struct Checkpoints {
  std::string state_path;
  RenderStateKey key;
  RenderState resume;
};

// Resumes from OUT.state when it exists and hooks the periodic writes of the output and the
// state into the render.
void set_up_checkpoints(const RenderOptions& o, const Scene& scene, RenderSettings& settings,
                        Checkpoints& c) {
  c.state_path = o.output + ".state";
  c.key =
      RenderStateKey{scene.hash,
                     settings.seed,
                     settings.sample_offset,
                     settings.crop.value_or(Window{0, 0, scene.camera.width, scene.camera.height}),
                     settings.aov_albedo,
                     settings.aov_normal,
                     settings.max_depth.value_or(scene.max_depth),
                     sampler_name(resolve_sampler(settings, scene)),
                     strategy_name(settings.strategy)};
  if (o.checkpoint > 0 && std::filesystem::exists(c.state_path)) {
    c.resume = read_render_state(c.state_path, c.key);
    settings.resume = &c.resume;
    std::fprintf(stderr, "render: resuming %s from its checkpoint: %lld samples done\n",
                 o.output.c_str(), (long long)c.resume.done);
  }
  if (o.checkpoint > 0) {
    settings.checkpoint_seconds = o.checkpoint;
    settings.on_checkpoint = [&o, &c](const RenderOutput& so_far, const RenderState& state) {
      write_image(o.output, so_far.image);  // mergeable as it stands
      write_render_state(c.state_path, c.key, state);
    };
  }
}

// After the render: the state kept while samples are missing (resumable), removed otherwise.
void finish_checkpoints(const RenderOptions& o, const Checkpoints& c, std::int64_t wanted,
                        const RenderOutput& result) {
  if (o.checkpoint <= 0) return;
  if (result.state.done < wanted)
    write_render_state(c.state_path, c.key, result.state);  // stopped early: resumable
  else
    std::filesystem::remove(c.state_path);
}

void print_stats(double load_seconds, double load_cpu_seconds, const RenderStats& st) {
  std::printf(
      "scene_load_s %.4f\nbvh_build_s %.4f\nrender_s %.4f\npaths %lld\npaths_per_s %.4g\nrays "
      "%llu\n"
      "rays_per_s %.4g\n",
      load_seconds, st.build_seconds, st.render_seconds, (long long)st.paths,
      double(st.paths) / std::max(st.render_seconds, 1e-9), (unsigned long long)st.rays,
      double(st.rays) / std::max(st.render_seconds, 1e-9));
  std::printf("scene_load_cpu_s %.4f\nbvh_build_cpu_s %.4f\nrender_cpu_s %.4f\nbvh_mb %.1f\n"
              "bvh_peak_mb %.1f\n",
              load_cpu_seconds, st.build_cpu_seconds, st.render_cpu_seconds, st.bvh_bytes / 1e6,
              st.bvh_peak_bytes / 1e6);
}

int run(int argc, char** argv) {
  CLI::App app{
      "render: path-trace a Mitsuba scene (0.6 / torrey or Mitsuba 3 XML) into a partial-sample "
      "float EXR"};
  app.set_version_flag("--version", fmt::format("Darkroom render {}", kVersion));
  RenderOptions o;
  add_options(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (o.output.empty() && !o.bench) fail("-o OUT.exr is required");
  // Checked here rather than by CLI11's validators, whose message prints the bound as a 300-digit
  // number.
  if (app.count("--spp") && o.spp <= 0)
    fail("--spp {}: must be a positive number of samples", o.spp);
  if (o.offset < 0) fail("--sample-offset {}: must be >= 0", o.offset);
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  o.threads);

  auto load_start = std::chrono::steady_clock::now();
  const std::clock_t load_cpu_start = std::clock();
  const LegacyDialect dialect = o.dialect == "torrey"    ? LegacyDialect::Torrey
                                : o.dialect == "mitsuba" ? LegacyDialect::Mitsuba
                                                         : LegacyDialect::Auto;
  Scene scene = load_scene(o.scene_path, parse_defines(o.define_items), {}, dialect);
  double load_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - load_start).count();
  const double load_cpu_seconds = double(std::clock() - load_cpu_start) / CLOCKS_PER_SEC;
  for (const std::string& w : scene.warnings)
    std::fprintf(stderr, "render: warning: %s\n", w.c_str());

  RenderSettings settings = render_settings(o, app, scene);
  if (o.bench) {
    print_embree_bench(scene, settings);
    return 0;
  }

  ProgressFn progress;
  bool bar = !o.quiet && isatty(fileno(stderr));
  if (bar) progress = print_progress;
  settings.stop = &stop_requested;
  if (!(o.checkpoint >= 0)) fail("--checkpoint {}: must be >= 0 seconds", o.checkpoint);
  Checkpoints checkpoints;
  set_up_checkpoints(o, scene, settings, checkpoints);
  RenderOutput result = render_scene(scene, settings, progress);
  if (bar) std::fprintf(stderr, "\n");
  if (result.stats.non_finite > 0)
    std::fprintf(stderr, "render: warning: %lld non-finite sample values counted as 0\n",
                 (long long)result.stats.non_finite);
  write_image(o.output, result.image);
  finish_checkpoints(o, checkpoints, settings.spp > 0 ? settings.spp : scene.sample_count, result);
  if (stop_requested.load()) {
    const SampleRange range = result.info.ranges.front();
    std::fprintf(stderr, "render: stopped by %s: wrote %s with samples [%lld, %lld)\n",
                 stop_signal == SIGINT ? "SIGINT" : "SIGTERM", o.output.c_str(),
                 (long long)range.begin, (long long)range.end);
    return 128 + int(stop_signal);  // the shells' status for that signal: the task did not finish
  }
  if (o.stats) print_stats(load_seconds, load_cpu_seconds, result.stats);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  darkroom::keep_freed_memory();
  install_stop_signals();
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render: %s\n", e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "render: unknown error\n");
    return 1;
  }
}
