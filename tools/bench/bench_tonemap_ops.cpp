// bench_tonemap_ops: in-memory speed of the tone-mapping operators against the memory-bandwidth
// floor, on one image read from a file (the same file tools/bench_tonemap.sh times end to end).
//
// The floor is a plain streaming copy of the image's float samples into a same-size buffer, run
// through the same parallel_for_rows helper (and so the same TBB threads) as the operators: the
// least any operator that reads the image and writes a new one must cost. Every figure is the
// median of --runs timed runs after one untimed warm-up run.
//
// Output, one figure per line, tab-separated (the script parses it; a person can read it):
//   <name> TAB <median s> TAB <min s> TAB <max s> TAB <description>
// Names starting with "stage:" break an operator into the library's public steps (informative).
// The local operators' figures (reinhard-local, reinhard-local_into, durand, durand_into,
// pipeline_reinhard-local, pipeline_durand; tools/bench_local.sh) run only when --only names them, so that
// tools/bench_tonemap.sh keeps timing what it always did.
#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/allocator.h"
#include "common/error.h"
#include "common/image_codecs.h"
#include "common/image_io.h"
#include "common/parallel.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/batch.h"
#include "tonemap/display_encoding.h"
#include "tonemap/drago.h"
#include "tonemap/durand.h"
#include "tonemap/luminance.h"
#include "tonemap/reinhard_global.h"
#include "tonemap/reinhard_local.h"

namespace {

using namespace darkroom;
using Clock = std::chrono::steady_clock;

struct Timing {
  double median, min, max;
};

// One untimed warm-up, then `runs` timed calls of fn(), each after an untimed setup().
template <typename Setup, typename Fn>
Timing time_runs_after(int runs, Setup&& setup, Fn&& fn) {
  setup();
  fn();
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    setup();
    const auto start = Clock::now();
    fn();
    t.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  const std::size_t n = t.size();
  const double median = n % 2 ? t[n / 2] : 0.5 * (t[n / 2 - 1] + t[n / 2]);
  return {median, t.front(), t.back()};
}

template <typename Fn>
Timing time_runs(int runs, Fn&& fn) {
  return time_runs_after(runs, [] {}, fn);
}

void print_timing(const std::string& name, const Timing& t, const std::string& what) {
  fmt::print("{}\t{:.6f}\t{:.6f}\t{:.6f}\t{}\n", name, t.median, t.min, t.max, what);
  std::fflush(stdout);
}

// Copies src into dst (same size) in row bands, in parallel, like an operator's output pass.
void parallel_copy(const Image& image, const float* src, float* dst) {
  const std::size_t row = std::size_t(image.width) * std::size_t(image.channels);
  parallel_for_rows(image.height, [&](int y0, int y1) {
    std::copy(src + std::size_t(y0) * row, src + std::size_t(y1) * row, dst + std::size_t(y0) * row);
  });
}

// Keeps the optimiser from dropping a result nobody reads.
template <typename T>
void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

}  // namespace

int main(int argc, char** argv) {
  // The programs' memory policy (every main() sets it): a result form's new image reuses the
  // planes the previous run freed, as the next image of a tonemap batch does. floor_new shows what
  // fresh memory costs instead.
  darkroom::keep_freed_memory();
  CLI::App app{"bench_tonemap_ops: in-memory time of each operator and of the copy floor"};
  std::string input;
  int runs = 5;
  int threads = 0;
  std::vector<std::string> only;
  app.add_option("input", input, "HDR image (float RGB, e.g. from hdrgen)")->required();
  app.add_option("--runs", runs, "timed runs per figure (median reported)")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_option("--threads", threads, "worker threads (default: all cores, like tonemap)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--only", only,
                 "run only these figures (e.g. --only drago, for a profiler); the local "
                 "operators' figures run only when named")
      ->delimiter(',');
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(threads));
    const int used_threads = threads > 0 ? threads : tbb::info::default_concurrency();

    // As tonemap does before any operator: read, then fix bad pixels (not timed here).
    Image image = read_image(input);
    fix_bad_pixels(image, BadPixelPolicy::clamp);
    if (image.has_alpha()) fail("{}: the benchmark wants an RGB image without alpha", input);
    const auto wanted = [&](const std::string& name) {
      return only.empty() || std::find(only.begin(), only.end(), name) != only.end();
    };
    // Times fn and prints the figure, unless --only leaves it out.
    const auto report = [&](const std::string& name, auto&& fn, const std::string& what) {
      if (wanted(name)) print_timing(name, time_runs(runs, fn), what);
    };
    const std::size_t samples = image.pixels.size();
    const double bytes = double(samples) * sizeof(float);
    fmt::print("# image\t{}x{}\t{} channels\t{:.1f} MB float\t{} threads\t{} runs\n", image.width,
               image.height, image.channels, bytes / 1e6, used_threads, runs);

    // The floor: read the input, write a same-size buffer whose pages are already mapped.
    std::vector<float> dst(samples, 1.0f);
    if (wanted("floor")) {
      const Timing floor = time_runs(runs, [&] { parallel_copy(image, image.pixels.data(), dst.data()); });
      print_timing("floor", floor,
                   fmt::format("parallel copy of the {:.0f} MB buffer into a mapped one ({:.1f} GB/s "
                               "read+write)", bytes / 1e6, 2 * bytes / floor.median / 1e9));
      keep(dst);
    }
    // The same copy into freshly allocated memory, as an operator returning a new image does:
    // the difference is the kernel mapping and zeroing the new pages.
    report("floor_new", [&] {
             std::unique_ptr<float[]> fresh(new float[samples]);
             parallel_copy(image, image.pixels.data(), fresh.get());
             keep(fresh);
           },
           "the same copy into a newly allocated buffer (page faults included)");

    const ReinhardGlobalParams reinhard_params;  // key 0.18, Lwhite = largest scaled luminance
    const DragoParams drago_params;              // bias 0.85, Ld_max 100, exposure 1
    // Result form: a new image per call, as tonemap_image (and so the CLI) uses the operators.
    report("reinhard", [&] { keep(reinhard_global(image, reinhard_params)); },
           "reinhard_global(image): result form, returns a new image");
    report("drago", [&] { keep(drago(image, drago_params)); }, "drago(image): result form");
    // Destination form into a buffer mapped by the warm-up run: the same memory traffic as the
    // floor (read the input, write an image), without the kernel's page faults.
    Image out;
    report("reinhard_into", [&] { keep(reinhard_global(image, reinhard_params, out)); },
           "reinhard_global(image, params, out): destination form, out reused");
    report("drago_into", [&] { keep(drago(image, drago_params, out)); },
           "drago(image, params, out): destination form, out reused");

    // In place, as tonemap itself runs them (tonemap_image): the input is restored, untimed,
    // before each run. Reads and writes the one buffer: the floor's traffic, without a second one.
    Image work = image;
    const auto restore = [&] { std::copy(image.pixels.begin(), image.pixels.end(), work.pixels.begin()); };
    if (wanted("reinhard_inplace"))
      print_timing("reinhard_inplace",
                   time_runs_after(runs, restore, [&] { keep(reinhard_global(work, reinhard_params, work)); }),
                   "reinhard_global(image, params, image): in place, as tonemap runs it");
    if (wanted("drago_inplace"))
      print_timing("drago_inplace", time_runs_after(runs, restore, [&] { keep(drago(work, drago_params, work)); }),
                   "drago(image, params, image): in place, as tonemap runs it");
    if (wanted("drago_exact_inplace")) {
      DragoParams exact = drago_params;
      exact.exact = true;
      print_timing("drago_exact_inplace", time_runs_after(runs, restore, [&] { keep(drago(work, exact, work)); }),
                   "the same with --exact: eq. 4 at every pixel instead of its table");
    }

    OperatorSettings settings;
    const DisplayEncodingParams srgb;  // what tonemap uses for a PNG
    report("pipeline_reinhard", [&] {
             keep(tonemap_image(image, ToneOperator::reinhard, settings, srgb, false));
           },
           "tonemap_image(reinhard): un-premultiply, operator in place, sRGB encode");
    report("pipeline_drago", [&] {
             keep(tonemap_image(image, ToneOperator::drago, settings, srgb, false));
           },
           "tonemap_image(drago): un-premultiply, operator in place, sRGB encode");

    // Pieces of the pipeline, through the library's public functions (informative).
    report("stage:luminance_stats", [&] { keep(luminance_stats(image, reinhard_params.weights)); },
           "luminance_stats(image): the operators' statistics pass (log-average, max, counts)");
    report("stage:image_copy", [&] {
             Image copy = image;
             keep(copy);
           },
           "Image copy into another image (a copying pipeline's cost; tonemap_image works in place)");
    if (wanted("stage:encode_srgb")) {
      Image encoded = reinhard_global(image, reinhard_params).image;
      report("stage:encode_srgb", [&] { encode_display(encoded, srgb); },
             "encode_display(sRGB) in place on an operator's output");
    }

    // The local operators, with their papers' defaults (opt-in, see the top of this file).
    const auto named = [&](const std::string& name) {
      return std::find(only.begin(), only.end(), name) != only.end();
    };
    const auto report_named = [&](const std::string& name, auto&& fn, const std::string& what) {
      if (named(name)) print_timing(name, time_runs(runs, fn), what);
    };
    const ReinhardLocalParams local_params;  // 8 scales, phi 8, fast Gaussians
    const DurandParams durand_params;        // sigma_s 2% of the larger side, grid cells 0.5 sigma
    report_named("reinhard-local", [&] { keep(reinhard_local(image, local_params)); },
                 "reinhard_local(image): result form, returns a new image");
    ReinhardLocalWorkspace workspace;
    Image local_out;
    report_named("reinhard-local_into", [&] { keep(reinhard_local(image, local_params, local_out, workspace)); },
                 "reinhard_local(image, params, out, workspace): destination form, out and planes reused");
    report_named("durand", [&] { keep(durand(image, durand_params)); },
                 "durand(image): result form, bilateral grid");
    report_named("durand_into", [&] { keep(durand(image, durand_params, out)); },
                 "durand(image, params, out): destination form, out reused");
    DurandParams durand_paper;
    durand_paper.base_floor_stops = 0;
    report_named("durand_paper", [&] { keep(durand(image, durand_paper)); },
                 "durand(image) with --base-floor 0: the paper's range, no floor percentile to rank");
    report_named("pipeline_reinhard-local", [&] {
                   keep(tonemap_image(image, ToneOperator::reinhard_local, settings, srgb, false));
                 },
                 "tonemap_image(reinhard-local): un-premultiply, operator in place, sRGB encode");
    report_named("pipeline_durand", [&] {
                   keep(tonemap_image(image, ToneOperator::durand, settings, srgb, false));
                 },
                 "tonemap_image(durand): un-premultiply, operator in place, sRGB encode");

    // PNG encoding of the drago pipeline's output: our encoder, filtering and deflating on every
    // core, and libpng's serial path, its reference (opt-in: they write a temporary file).
    if (named("png_write") || named("png_write_libpng")) {
      const Image display = tonemap_image(image, ToneOperator::drago, settings, srgb, false);
      const std::string file = (std::filesystem::temp_directory_path() /
                                fmt::format("darkroom-bench-{}.png", ::getpid())).string();
      const WriteOptions png;  // 8 bits, avg filter, zlib level 6: tonemap's defaults
      report_named("png_write", [&] { write_png(file, file, display, png); },
                   "write_png(drago's sRGB output): 8-bit, avg filter, level 6, on every core");
      report_named("png_write_libpng", [&] { write_png(file, file, display, png, PngEncoder::libpng); },
                   "the same through libpng's serial filter and deflate (the reference)");
      std::filesystem::remove(file);
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_tonemap_ops: {}\n", e.what());
    return 1;
  }
}
