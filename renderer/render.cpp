#include "renderer/render.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Per-pixel sums in double, added one sample at a time in sample order: the result depends only
// on the samples, not on how passes or threads split them.
struct Accumulator {
  std::vector<double> sum, sum2, albedo, normal;
};

}  // namespace

RenderOutput render_scene(const Scene& scene, const RenderSettings& settings,
                          const ProgressFn& progress) {
  const Camera& camera = scene.camera;
  Window crop = settings.crop.value_or(Window{0, 0, camera.width, camera.height});
  if (crop.width <= 0 || crop.height <= 0 || crop.x < 0 || crop.y < 0 ||
      crop.x + crop.width > camera.width || crop.y + crop.height > camera.height)
    fail("--crop {},{},{},{} is not inside the {}x{} film", crop.x, crop.y, crop.x + crop.width,
         crop.y + crop.height, camera.width, camera.height);
  const std::int64_t spp = settings.spp > 0 ? settings.spp : scene.sample_count;
  if (spp <= 0) fail("--spp must be positive");
  if (settings.sample_offset < 0) fail("--sample-offset must not be negative");
  // Sample indices are int64: the last one, K + N - 1, must fit (a wrapped index would repeat
  // samples 0, 1, ... and a merge would count them twice).
  if (settings.sample_offset > std::numeric_limits<std::int64_t>::max() - spp)
    fail("--sample-offset {} + --spp {} is past the last sample index (2^63 - 1)", settings.sample_offset, spp);

  RenderOutput out;
  EmbreeScene embree(scene);
  LightSet lights(scene);
  out.stats.build_seconds = embree.build_seconds();
  PathSettings path_settings;
  path_settings.max_depth = settings.max_depth.value_or(scene.max_depth);
  path_settings.strategy = settings.strategy;
  PathContext context{scene, embree, lights, path_settings};

  const int pixels = crop.width * crop.height;
  Accumulator acc;
  acc.sum.assign(std::size_t(pixels) * 3, 0.0);
  acc.sum2.assign(std::size_t(pixels) * 3, 0.0);
  if (settings.aov_albedo) acc.albedo.assign(std::size_t(pixels) * 3, 0.0);
  if (settings.aov_normal) acc.normal.assign(std::size_t(pixels) * 3, 0.0);

  std::atomic<std::uint64_t> rays{0};
  std::atomic<std::int64_t> non_finite{0};
  std::atomic<std::int64_t> paths_done{0};
  std::mutex progress_mutex;
  Clock::time_point last_report = Clock::now();
  const auto start = Clock::now();
  const double total_paths = double(spp) * pixels;

  // Samples [first, first + count) of every pixel of the crop.
  auto run_pass = [&](std::int64_t first, std::int64_t count) {
    // Many small tasks for tiny images with many samples; a row or so otherwise.
    int grain =
        std::clamp(int(4096 / std::max<std::int64_t>(count, 1)), 1, std::max(1, crop.width));
    parallel_for_rows(
        pixels,
        [&](int begin, int end) {
          // Denormals flushed in every thread that renders (TBB workers start without it).
          _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
          _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
          std::uint64_t local_rays = 0;
          std::int64_t local_bad = 0;
          for (int i = begin; i < end; ++i) {
            int x = crop.x + i % crop.width, y = crop.y + i / crop.width;
            std::uint64_t pixel_id =
                std::uint64_t(y) * std::uint64_t(camera.width) + std::uint64_t(x);
            double* s = &acc.sum[3 * std::size_t(i)];
            double* s2 = &acc.sum2[3 * std::size_t(i)];
            for (std::int64_t j = first; j < first + count; ++j) {
              Rng rng(settings.seed, pixel_id, std::uint64_t(j));
              float fx = float(x) + rng.next_float(),
                    fy = float(y) + rng.next_float();  // box filter
              V3f o, d;
              camera_ray(camera, fx, fy, o, d);
              PathResult r = trace_path(context, o, d, rng);
              local_rays += r.rays;
              for (int c = 0; c < 3; ++c) {
                double v = r.radiance[c];
                if (!std::isfinite(v)) {
                  v = 0;
                  ++local_bad;
                }
                s[c] += v;
                s2[c] += v * v;
              }
              if (!acc.albedo.empty())
                for (int c = 0; c < 3; ++c) acc.albedo[3 * std::size_t(i) + c] += r.albedo[c];
              if (!acc.normal.empty())
                for (int c = 0; c < 3; ++c) acc.normal[3 * std::size_t(i) + c] += r.normal[c];
            }
          }
          rays += local_rays;
          non_finite += local_bad;
          std::int64_t done = paths_done += std::int64_t(end - begin) * count;
          if (progress && progress_mutex.try_lock()) {
            std::lock_guard<std::mutex> lock(progress_mutex, std::adopt_lock);
            if (seconds_since(last_report) > 0.25) {
              last_report = Clock::now();
              double elapsed = seconds_since(start);
              double rate = elapsed > 0 ? double(done) / elapsed : 0;
              double left = rate > 0 ? (total_paths - double(done)) / rate : 0;
              progress(double(done) / total_paths, rate, left);
            }
          }
        },
        grain);
  };

  // Passes of whole samples, growing while they are short, so --time-limit can stop between
  // two of them; the per-pixel order of samples is the same whatever the pass sizes.
  std::int64_t done = 0, batch = 1;
  while (done < spp) {
    if (settings.stop && settings.stop->load() && done > 0) break;
    double elapsed = seconds_since(start);
    std::int64_t count = std::min(batch, spp - done);
    if (settings.time_limit > 0 && done > 0) {
      if (elapsed >= settings.time_limit) break;
      double per_sample = elapsed / double(done);
      auto fits = std::int64_t((settings.time_limit - elapsed) / std::max(per_sample, 1e-9));
      if (fits < 1) break;
      count = std::min(count, fits);
    }
    auto pass_start = Clock::now();
    run_pass(settings.sample_offset + done, count);
    done += count;
    if (seconds_since(pass_start) < 0.5) batch *= 2;
  }
  out.stats.render_seconds = seconds_since(start);
  out.stats.paths = done * pixels;
  out.stats.rays = rays.load();
  out.stats.non_finite = non_finite.load();
  if (progress)
    progress(double(done) / double(spp),
             double(out.stats.paths) / std::max(out.stats.render_seconds, 1e-9), 0);

  std::vector<std::string> names = {
      "R", "G", "B", kMoment2Channels[0], kMoment2Channels[1], kMoment2Channels[2]};
  if (settings.aov_albedo) names.insert(names.end(), {"albedo.R", "albedo.G", "albedo.B"});
  if (settings.aov_normal) names.insert(names.end(), {"normal.X", "normal.Y", "normal.Z"});
  Image image(crop.width, crop.height, names);
  image.data_window = crop;
  image.display_window = Window{0, 0, camera.width, camera.height};
  const double inv = 1.0 / double(done);
  for (int i = 0; i < pixels; ++i) {
    float* p = image.pixels.data() + std::size_t(i) * image.channels;
    int c = 0;
    for (int k = 0; k < 3; ++k) p[c++] = float(acc.sum[3 * std::size_t(i) + k] * inv);
    for (int k = 0; k < 3; ++k) p[c++] = float(acc.sum2[3 * std::size_t(i) + k] * inv);
    for (int k = 0; k < 3 && !acc.albedo.empty(); ++k)
      p[c++] = float(acc.albedo[3 * std::size_t(i) + k] * inv);
    for (int k = 0; k < 3 && !acc.normal.empty(); ++k)
      p[c++] = float(acc.normal[3 * std::size_t(i) + k] * inv);
  }
  out.info.samples = done;
  out.info.ranges = {SampleRange{settings.sample_offset, settings.sample_offset + done}};
  out.info.seed = settings.seed;
  out.info.scene_hash = scene.hash;
  out.info.max_depth = path_settings.max_depth;
  out.info.render_seconds = out.stats.render_seconds;
  store_partial_info(out.info, image.attributes);
  out.image = std::move(image);
  return out;
}

}  // namespace darkroom
