#include "renderer/render.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <ctime>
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

// std::clock is the process's CPU time, every thread's (POSIX).
double cpu_seconds_since(std::clock_t start) { return double(std::clock() - start) / CLOCKS_PER_SEC; }

// The part of the film rendered: --crop, which must lie inside the film, or the whole film.
Window film_window(const Camera& camera, const std::optional<Window>& requested) {
  Window crop = requested.value_or(Window{0, 0, camera.width, camera.height});
  if (crop.width <= 0 || crop.height <= 0 || crop.x < 0 || crop.y < 0 ||
      crop.x + crop.width > camera.width || crop.y + crop.height > camera.height)
    fail("--crop {},{},{},{} is not inside the {}x{} film", crop.x, crop.y, crop.x + crop.width,
         crop.y + crop.height, camera.width, camera.height);
  return crop;
}

// Samples per pixel: --spp or the scene's sampleCount, with the range they take checked.
std::int64_t checked_sample_count(const RenderSettings& settings, const Scene& scene) {
  const std::int64_t spp = settings.spp > 0 ? settings.spp : scene.sample_count;
  if (spp <= 0) fail("--spp must be positive");
  if (settings.sample_offset < 0) fail("--sample-offset must not be negative");
  // Sample indices are int64: the last one, K + N - 1, must fit (a wrapped index would repeat
  // samples 0, 1, ... and a merge would count them twice).
  if (settings.sample_offset > std::numeric_limits<std::int64_t>::max() - spp)
    fail("--sample-offset {} + --spp {} is past the last sample index (2^63 - 1)",
         settings.sample_offset, spp);
  return spp;
}

// The sums a render starts from: the state it resumes, which must fit it, or zeros.
RenderState starting_state(const RenderSettings& settings, int pixels, std::int64_t spp) {
  RenderState acc;
  if (settings.resume) {
    acc = *settings.resume;
    const std::size_t n = std::size_t(pixels) * 3;
    if (acc.sum.size() != n || acc.sum2.size() != n ||
        acc.albedo.size() != (settings.aov_albedo ? n : 0) ||
        acc.normal.size() != (settings.aov_normal ? n : 0) || acc.done < 0 || acc.done > spp)
      fail("the render state to resume does not fit this render (crop, AOVs or sample count)");
  } else {
    acc.sum.assign(std::size_t(pixels) * 3, 0.0);
    acc.sum2.assign(std::size_t(pixels) * 3, 0.0);
    if (settings.aov_albedo) acc.albedo.assign(std::size_t(pixels) * 3, 0.0);
    if (settings.aov_normal) acc.normal.assign(std::size_t(pixels) * 3, 0.0);
  }
  return acc;
}

// Camera rays go to Embree in packets (~4x the single-ray throughput on them; the Cornell box
// at 128^2 takes 13% less time for direct light, 7% at depth 8): one sample index of up to 16
// neighbouring pixels of a film row, the packet being a fixed 16-pixel span of the film
// (x / 16) cut by the crop, so that threads, pass sizes and sample offsets never change which
// rays share a packet (a packet may decide an exact tie between overlapping coplanar faces
// otherwise than a single ray). Not under the independent sampler, whose renders stay bit for
// bit those of earlier builds (and torrey's scenes have such faces: 0.4% of
// cbox_point_light's pixels would change).
struct FilmSpans {
  static constexpr int kSpan = EmbreeScene::kPacketSize;
  explicit FilmSpans(const Window& window)
      : crop(window),
        first_span(window.x / kSpan),
        per_row((window.x + window.width - 1) / kSpan - first_span + 1),
        count(per_row * window.height) {}

  // Span `index` (row by row): its film row, first pixel x0 and pixel count n, and the index
  // of its first pixel in the crop.
  struct Span {
    int y, x0, n;
    std::size_t first_pixel;
  };
  Span span(int index) const {
    Span s;
    s.y = crop.y + index / per_row;
    const int span_x = (first_span + index % per_row) * kSpan;
    s.x0 = std::max(crop.x, span_x);
    s.n = std::min(crop.x + crop.width, span_x + kSpan) - s.x0;
    s.first_pixel = std::size_t(s.y - crop.y) * crop.width + (s.x0 - crop.x);
    return s;
  }

  Window crop;
  int first_span, per_row, count;
};

// What the threads of a render count together, and the progress report made from it.
struct RenderCounters {
  std::atomic<std::uint64_t> rays{0};
  std::atomic<std::int64_t> non_finite{0};
  std::atomic<std::int64_t> paths_done{0};
  std::mutex progress_mutex;
  Clock::time_point last_report = Clock::now();
  Clock::time_point start = Clock::now();
  std::clock_t cpu_start = std::clock();
  double total_paths = 0;  // this run's paths (after a resume)

  // Adds one task's counts; reports progress at most every 0.25 s, from one thread at a time.
  void add(std::uint64_t task_rays, std::int64_t task_bad, std::int64_t task_paths,
           const ProgressFn& progress) {
    rays += task_rays;
    non_finite += task_bad;
    std::int64_t done = paths_done += task_paths;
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
  }
};

// One render's tracing: the scene as Embree and the lights see it, the film's spans, and the
// sums the passes add to.
class Render {
 public:
  Render(const Scene& scene, const RenderSettings& settings, const Window& crop)
      : scene_(scene),
        settings_(settings),
        crop_(crop),
        embree_(scene),
        lights_(scene, settings.light_selection),
        path_settings_{settings.max_depth.value_or(scene.max_depth), scene.integrator.rr_depth,
                       settings.strategy},
        context_{scene, embree_, lights_, path_settings_},
        sampler_(resolve_sampler(settings, scene)),
        packets_(sampler_ != SamplerKind::Independent),
        spans_(crop) {}

  const EmbreeScene& embree() const { return embree_; }

  // Samples [first, first + count) of every pixel of the crop, added to acc.
  void run_pass(std::int64_t first, std::int64_t count, RenderState& acc, RenderCounters& counters,
                const ProgressFn& progress) const {
    // Many small tasks for tiny images with many samples; a row or so otherwise.
    const int grain = std::clamp(int(256 / std::max<std::int64_t>(count, 1)), 1, spans_.per_row);
    parallel_for_rows(
        spans_.count,
        [&](int begin, int end) {
          // Denormals flushed in every thread that renders (TBB workers start without it).
          _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
          _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
          TaskCounts counts;
          for (int span = begin; span < end; ++span)
            trace_span(spans_.span(span), first, count, acc, counts);
          counters.add(counts.rays, counts.bad, counts.paths, progress);
        },
        grain);
  }

  // The output for the first `done` samples of the range, from the sums.
  RenderOutput output(const RenderState& acc, std::int64_t done, Clock::time_point start) const {
    RenderOutput result;
    std::vector<std::string> names = {
        "R", "G", "B", kMoment2Channels[0], kMoment2Channels[1], kMoment2Channels[2]};
    if (settings_.aov_albedo) names.insert(names.end(), {"albedo.R", "albedo.G", "albedo.B"});
    if (settings_.aov_normal) names.insert(names.end(), {"normal.X", "normal.Y", "normal.Z"});
    Image image(crop_.width, crop_.height, names);
    image.data_window = crop_;
    image.display_window = Window{0, 0, scene_.camera.width, scene_.camera.height};
    const double inv = 1.0 / double(done);
    const int pixels = crop_.width * crop_.height;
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
    result.info.ranges = {SampleRange{settings_.sample_offset, settings_.sample_offset + done}};
    result.info.seed = settings_.seed;
    result.info.sampler = sampler_name(sampler_);
    result.info.scene_hash = scene_.hash;
    result.info.max_depth = path_settings_.max_depth;
    result.info.strategy = strategy_name(path_settings_.strategy);
    result.info.render_seconds = seconds_since(start);
    store_partial_info(result.info, image.attributes);
    result.image = std::move(image);
    return result;
  }

 private:
  struct TaskCounts {
    std::uint64_t rays = 0;
    std::int64_t bad = 0, paths = 0;
  };

  // Samples [first, first + count) of the pixels of one span, each sample's camera rays of
  // the span traced together (as one packet when packets_ is set). The camera position: the
  // pixel's corner plus a uniform point for the unit box, else a filter-importance-sampled
  // offset from its centre and its weight on everything the path returns (pixel_filter.h).
  void trace_span(const FilmSpans::Span& s, std::int64_t first, std::int64_t count,
                  RenderState& acc, TaskCounts& counts) const {
    constexpr int kSpan = FilmSpans::kSpan;
    const Camera& camera = scene_.camera;
    const PixelFilter& filter = scene_.filter;
    for (std::int64_t j = first; j < first + count; ++j) {
      std::optional<Sampler> rngs[kSpan];
      float weights[kSpan];  // the filter's, when it is not the unit box
      V3f origins[kSpan], directions[kSpan];
      float t_max[kSpan];
      PacketHit hits[kSpan];
      for (int k = 0; k < s.n; ++k) {
        const int x = s.x0 + k;
        const std::uint64_t pixel_id =
            std::uint64_t(s.y) * std::uint64_t(camera.width) + std::uint64_t(x);
        Sampler& rng = rngs[k].emplace(sampler_, settings_.seed, pixel_id, std::uint64_t(j));
        const V2f u = rng.next_2d();
        if (filter.unit_box()) {
          camera_ray(camera, float(x) + u.x, float(s.y) + u.y, origins[k], directions[k]);
        } else {
          const FilterSample f = sample_filter(filter, u);
          weights[k] = f.weight;
          camera_ray(camera, float(x) + 0.5f + f.offset.x, float(s.y) + 0.5f + f.offset.y,
                     origins[k], directions[k]);
        }
        if (packets_) t_max[k] = camera_ray_length(camera, directions[k]);
      }
      if (packets_) embree_.intersect_packet(s.n, origins, directions, t_max, hits);
      for (int k = 0; k < s.n; ++k) {
        PathResult r = trace_path(context_, origins[k], directions[k], *rngs[k],
                                  packets_ ? &hits[k] : nullptr);
        if (!filter.unit_box()) {
          r.radiance *= weights[k];
          r.albedo *= weights[k];
          r.normal *= weights[k];
        }
        counts.rays += r.rays;
        accumulate(acc, s.first_pixel + std::size_t(k), r, counts);
      }
    }
    counts.paths += std::int64_t(s.n) * count;
  }

  // One sample of pixel i added to the sums; a non-finite value counts as 0.
  static void accumulate(RenderState& acc, std::size_t i, const PathResult& r, TaskCounts& counts) {
    for (int c = 0; c < 3; ++c) {
      double v = r.radiance[c];
      if (!std::isfinite(v)) {
        v = 0;
        ++counts.bad;
      }
      acc.sum[3 * i + c] += v;
      acc.sum2[3 * i + c] += v * v;
    }
    if (!acc.albedo.empty())
      for (int c = 0; c < 3; ++c) acc.albedo[3 * i + c] += r.albedo[c];
    if (!acc.normal.empty())
      for (int c = 0; c < 3; ++c) acc.normal[3 * i + c] += r.normal[c];
  }

  const Scene& scene_;
  const RenderSettings& settings_;
  const Window crop_;
  EmbreeScene embree_;
  LightSet lights_;
  const PathSettings path_settings_;
  const PathContext context_;
  const SamplerKind sampler_;
  const bool packets_;
  const FilmSpans spans_;
};

// How many samples the next pass takes: `batch`, no more than are left, and under a time limit
// no more than fit in the time left at the speed so far; 0 when it is time to stop (a stop
// request or the time limit, never before the first pass).
std::int64_t next_pass_samples(const RenderSettings& settings, std::int64_t batch,
                               std::int64_t left, std::int64_t done_here, std::int64_t done_total,
                               double elapsed) {
  if (settings.stop && settings.stop->load() && done_total > 0) return 0;
  std::int64_t count = std::min(batch, left);
  if (settings.time_limit > 0 && done_here > 0) {
    if (elapsed >= settings.time_limit) return 0;
    double per_sample = elapsed / double(done_here);
    auto fits = std::int64_t((settings.time_limit - elapsed) / std::max(per_sample, 1e-9));
    if (fits < 1) return 0;
    count = std::min(count, fits);
  }
  return count;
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
    fail(
        "--strategy {}: the scene's integrator is 'direct', whose emitter_samples and bsdf_samples "
        "choose the strategy (bsdf_samples 0 = light only, emitter_samples 0 = BSDF only)",
        name);
}

RenderOutput render_scene(const Scene& scene, const RenderSettings& settings,
                          const ProgressFn& progress) {
  const Window crop = film_window(scene.camera, settings.crop);
  const std::int64_t spp = checked_sample_count(settings, scene);
  const Render render(scene, settings, crop);
  const int pixels = crop.width * crop.height;
  RenderState acc = starting_state(settings, pixels, spp);
  RenderCounters counters;
  counters.total_paths = double(spp - acc.done) * pixels;

  // Passes of whole samples, growing while they are short, so --time-limit, a stop request and
  // checkpoints come between two of them; the per-pixel order of samples is the same whatever
  // the pass sizes.
  const std::int64_t resumed = acc.done;
  std::int64_t batch = 1;
  auto last_checkpoint = Clock::now();
  while (acc.done < spp) {
    const std::int64_t count =
        next_pass_samples(settings, batch, spp - acc.done, acc.done - resumed, acc.done,
                          seconds_since(counters.start));
    if (count == 0) break;
    auto pass_start = Clock::now();
    render.run_pass(settings.sample_offset + acc.done, count, acc, counters, progress);
    acc.done += count;
    if (seconds_since(pass_start) < 0.5) batch *= 2;
    if (settings.on_checkpoint && acc.done < spp &&
        seconds_since(last_checkpoint) >= settings.checkpoint_seconds) {
      settings.on_checkpoint(render.output(acc, acc.done, counters.start), acc);
      last_checkpoint = Clock::now();
    }
  }
  assert(acc.done > 0);  // a stop or a time limit waits for the first pass
  const double render_seconds = seconds_since(counters.start);
  const double render_cpu_seconds = cpu_seconds_since(counters.cpu_start);
  const std::int64_t paths = (acc.done - resumed) * pixels;
  if (progress)
    progress(double(acc.done) / double(spp), double(paths) / std::max(render_seconds, 1e-9), 0);
  RenderOutput result = render.output(acc, acc.done, counters.start);
  result.stats.build_seconds = render.embree().build_seconds();
  result.stats.build_cpu_seconds = render.embree().build_cpu_seconds();
  result.stats.bvh_bytes = render.embree().bvh_bytes();
  result.stats.bvh_peak_bytes = render.embree().bvh_peak_bytes();
  result.stats.render_seconds = render_seconds;
  result.stats.render_cpu_seconds = render_cpu_seconds;
  result.stats.paths = paths;
  result.stats.rays = counters.rays.load();
  result.stats.non_finite = counters.non_finite.load();
  result.state = std::move(acc);
  return result;
}

}  // namespace darkroom
