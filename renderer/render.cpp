#include "renderer/render.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <optional>

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

void check_max_depth_option(int max_depth, const Scene& scene) {
  if (max_depth < -1 || max_depth == 0) fail("--max-depth {}: must be -1 or positive", max_depth);
  if (scene.integrator.type == IntegratorSettings::Type::Direct)
    fail("--max-depth {}: the scene's integrator is 'direct' (always depth 2)", max_depth);
}

void check_strategy_option(const std::string& name, const Scene& scene) {
  if (!parse_strategy_name(name)) fail("--strategy {}: must be mis, bsdf or light", name);
  if (scene.integrator.type == IntegratorSettings::Type::Direct)
    fail("--strategy {}: the scene's integrator is 'direct', whose emitter_samples and bsdf_samples "
         "choose the strategy (bsdf_samples 0 = light only, emitter_samples 0 = BSDF only)",
         name);
}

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
  path_settings.roulette_depth = scene.integrator.rr_depth;
  PathContext context{scene, embree, lights, path_settings};
  const SamplerKind sampler = resolve_sampler(settings, scene);

  const int pixels = crop.width * crop.height;
  RenderState acc;
  if (settings.resume) {
    acc = *settings.resume;
    const std::size_t n = std::size_t(pixels) * 3;
    if (acc.sum.size() != n || acc.sum2.size() != n || acc.albedo.size() != (settings.aov_albedo ? n : 0) ||
        acc.normal.size() != (settings.aov_normal ? n : 0) || acc.done < 0 || acc.done > spp)
      fail("the render state to resume does not fit this render (crop, AOVs or sample count)");
  } else {
    acc.sum.assign(std::size_t(pixels) * 3, 0.0);
    acc.sum2.assign(std::size_t(pixels) * 3, 0.0);
    if (settings.aov_albedo) acc.albedo.assign(std::size_t(pixels) * 3, 0.0);
    if (settings.aov_normal) acc.normal.assign(std::size_t(pixels) * 3, 0.0);
  }

  std::atomic<std::uint64_t> rays{0};
  std::atomic<std::int64_t> non_finite{0};
  std::atomic<std::int64_t> paths_done{0};
  std::mutex progress_mutex;
  Clock::time_point last_report = Clock::now();
  const auto start = Clock::now();
  const double total_paths = double(spp - acc.done) * pixels;  // this run's paths (after a resume)

  // Camera rays go to Embree in packets (~4x the single-ray throughput on them; the Cornell box
  // at 128^2 takes 13% less time for direct light, 7% at depth 8): one sample index of up to 16
  // neighbouring pixels of a film row, the packet being a fixed 16-pixel span of the film
  // (x / 16) cut by the crop, so that threads, pass sizes and sample offsets never change which
  // rays share a packet (a packet may decide an exact tie between overlapping coplanar faces
  // otherwise than a single ray). Not under the independent sampler, whose renders stay bit for
  // bit those of earlier builds (and torrey's scenes have such faces: 0.4% of
  // cbox_point_light's pixels would change).
  constexpr int kSpan = EmbreeScene::kPacketSize;
  const bool packets = sampler != SamplerKind::Independent;
  const int first_span = crop.x / kSpan, last_span = (crop.x + crop.width - 1) / kSpan;
  const int spans_per_row = last_span - first_span + 1;
  const int spans = spans_per_row * crop.height;

  // Samples [first, first + count) of every pixel of the crop.
  auto run_pass = [&](std::int64_t first, std::int64_t count) {
    // Many small tasks for tiny images with many samples; a row or so otherwise.
    const int grain = std::clamp(int(256 / std::max<std::int64_t>(count, 1)), 1, spans_per_row);
    parallel_for_rows(
        spans,
        [&](int begin, int end) {
          // Denormals flushed in every thread that renders (TBB workers start without it).
          _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
          _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
          std::uint64_t local_rays = 0;
          std::int64_t local_bad = 0, local_paths = 0;
          for (int span = begin; span < end; ++span) {
            const int y = crop.y + span / spans_per_row;
            const int span_x = (first_span + span % spans_per_row) * kSpan;
            const int x0 = std::max(crop.x, span_x);
            const int n = std::min(crop.x + crop.width, span_x + kSpan) - x0;
            const std::size_t first_pixel = std::size_t(y - crop.y) * crop.width + (x0 - crop.x);
            for (std::int64_t j = first; j < first + count; ++j) {
              std::optional<Sampler> rngs[kSpan];
              V3f origins[kSpan], directions[kSpan];
              float t_max[kSpan];
              PacketHit hits[kSpan];
              for (int k = 0; k < n; ++k) {
                const int x = x0 + k;
                const std::uint64_t pixel_id =
                    std::uint64_t(y) * std::uint64_t(camera.width) + std::uint64_t(x);
                Sampler& rng = rngs[k].emplace(sampler, settings.seed, pixel_id, std::uint64_t(j));
                const V2f in_pixel = rng.next_2d();  // box filter
                camera_ray(camera, float(x) + in_pixel.x, float(y) + in_pixel.y, origins[k],
                           directions[k]);
                if (packets) t_max[k] = camera_ray_length(camera, directions[k]);
              }
              if (packets) embree.intersect_packet(n, origins, directions, t_max, hits);
              for (int k = 0; k < n; ++k) {
                const std::size_t i = first_pixel + std::size_t(k);
                PathResult r = trace_path(context, origins[k], directions[k], *rngs[k],
                                          packets ? &hits[k] : nullptr);
                local_rays += r.rays;
                for (int c = 0; c < 3; ++c) {
                  double v = r.radiance[c];
                  if (!std::isfinite(v)) {
                    v = 0;
                    ++local_bad;
                  }
                  acc.sum[3 * i + c] += v;
                  acc.sum2[3 * i + c] += v * v;
                }
                if (!acc.albedo.empty())
                  for (int c = 0; c < 3; ++c) acc.albedo[3 * i + c] += r.albedo[c];
                if (!acc.normal.empty())
                  for (int c = 0; c < 3; ++c) acc.normal[3 * i + c] += r.normal[c];
              }
            }
            local_paths += std::int64_t(n) * count;
          }
          rays += local_rays;
          non_finite += local_bad;
          std::int64_t done = paths_done += local_paths;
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

  // The output for the first `done` samples of the range, from the sums.
  auto make_output = [&](std::int64_t done) {
    RenderOutput result;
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
    result.info.samples = done;
    result.info.ranges = {SampleRange{settings.sample_offset, settings.sample_offset + done}};
    result.info.seed = settings.seed;
    result.info.sampler = sampler_name(sampler);
    result.info.scene_hash = scene.hash;
    result.info.max_depth = path_settings.max_depth;
    result.info.strategy = strategy_name(path_settings.strategy);
    result.info.render_seconds = seconds_since(start);
    store_partial_info(result.info, image.attributes);
    result.image = std::move(image);
    return result;
  };

  // Passes of whole samples, growing while they are short, so --time-limit, a stop request and
  // checkpoints come between two of them; the per-pixel order of samples is the same whatever
  // the pass sizes.
  const std::int64_t resumed = acc.done;
  std::int64_t batch = 1;
  auto last_checkpoint = Clock::now();
  while (acc.done < spp) {
    const std::int64_t done_here = acc.done - resumed;
    if (settings.stop && settings.stop->load() && acc.done > 0) break;
    double elapsed = seconds_since(start);
    std::int64_t count = std::min(batch, spp - acc.done);
    if (settings.time_limit > 0 && done_here > 0) {
      if (elapsed >= settings.time_limit) break;
      double per_sample = elapsed / double(done_here);
      auto fits = std::int64_t((settings.time_limit - elapsed) / std::max(per_sample, 1e-9));
      if (fits < 1) break;
      count = std::min(count, fits);
    }
    auto pass_start = Clock::now();
    run_pass(settings.sample_offset + acc.done, count);
    acc.done += count;
    if (seconds_since(pass_start) < 0.5) batch *= 2;
    if (settings.on_checkpoint && acc.done < spp && seconds_since(last_checkpoint) >= settings.checkpoint_seconds) {
      settings.on_checkpoint(make_output(acc.done), acc);
      last_checkpoint = Clock::now();
    }
  }
  assert(acc.done > 0);  // a stop or a time limit waits for the first pass
  const double render_seconds = seconds_since(start);
  const std::int64_t paths = (acc.done - resumed) * pixels;
  if (progress) progress(double(acc.done) / double(spp), double(paths) / std::max(render_seconds, 1e-9), 0);
  RenderOutput result = make_output(acc.done);
  result.stats = out.stats;
  result.stats.render_seconds = render_seconds;
  result.stats.paths = paths;
  result.stats.rays = rays.load();
  result.stats.non_finite = non_finite.load();
  result.state = std::move(acc);
  return result;
}

}  // namespace darkroom
