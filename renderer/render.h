// Rendering a scene into a partial-sample image (common/partial_render.h): the mean and the mean
// of squares of samples [sample_offset, sample_offset + spp) of every pixel, in memory. Writing
// the file is the caller's job (render_main.cpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>

#include "common/image.h"
#include "common/partial_render.h"
#include "renderer/integrator.h"
#include "renderer/scene.h"

namespace darkroom {

// The exact state of a render after its first `done` samples: per-pixel sums in double, added one
// sample at a time in sample order, so they depend only on the samples, not on how passes or
// threads split them. A render resumed from it is bit for bit the uninterrupted one.
struct RenderState {
  std::int64_t done = 0;
  std::vector<double> sum, sum2, albedo, normal;  // 3 per pixel of the crop; AOVs empty unless asked
};

struct RenderOutput;

struct RenderSettings {
  std::int64_t spp = 0;            // 0: the scene's sampleCount
  std::int64_t sample_offset = 0;  // first sample index K: this render holds [K, K + spp)
  std::uint32_t seed = 0;
  std::optional<SamplerKind> sampler;  // unset: the scene's <sampler>, else kDefaultSampler
  std::optional<int> max_depth;  // overrides the scene's integrator maxDepth
  double time_limit = 0;         // seconds; 0 = none. Stops at a whole-sample boundary.
  std::optional<Window> crop;    // in pixels of the full film; x, y, width, height
  bool aov_albedo = false, aov_normal = false;
  LightStrategy strategy = LightStrategy::Mis;
  LightSelection light_selection = LightSelection::Power;  // noise only, not the expectation
  // When set (by a signal handler, say), the render stops at the next whole-sample boundary, as
  // at a time limit: the result holds the whole samples done, at least one.
  const std::atomic<bool>* stop = nullptr;
  // Continue from this state (samples [sample_offset, sample_offset + done) already summed);
  // its sizes must match the crop and AOVs, which the caller checks (render_state.h).
  const RenderState* resume = nullptr;
  // Called at whole-sample boundaries, at most every checkpoint_seconds, with the output so far
  // and its state (render_main.cpp writes both, atomically).
  double checkpoint_seconds = 0;
  std::function<void(const RenderOutput&, const RenderState&)> on_checkpoint;
};

struct RenderStats {
  std::int64_t paths = 0;
  std::uint64_t rays = 0;
  std::int64_t non_finite = 0;  // sample values that were NaN/inf, counted as 0
  double build_seconds = 0;     // Embree BVH
  double render_seconds = 0;    // tracing only
  // Process CPU seconds (all threads) of the same two phases: against their wall seconds, how
  // many cores each used, and a cost that other work on the machine inflates less.
  double build_cpu_seconds = 0, render_cpu_seconds = 0;
  std::int64_t bvh_bytes = 0, bvh_peak_bytes = 0;  // EmbreeScene::bvh_bytes, bvh_peak_bytes
};

struct RenderOutput {
  Image image;             // R, G, B, moment2.R/G/B [, albedo.R/G/B] [, normal.X/Y/Z]
  PartialRenderInfo info;  // also stored in image.attributes
  RenderStats stats;
  RenderState state;       // the sums behind `image`, to resume from (render_state.h)
};

// Called now and then from the rendering threads (never concurrently): fraction done, samples
// (paths) per second so far, estimated seconds left.
using ProgressFn =
    std::function<void(double fraction, double samples_per_second, double seconds_left)>;

// A --max-depth for `scene`, or a UserError: -1 or positive, and not with the direct integrator
// (Mitsuba's `direct` has no depth: always emitters plus one reflection). render and
// darkroom-submit (which checks it once at submission) share it.
void check_max_depth_option(int max_depth, const Scene& scene);
// A --strategy for `scene`, or a UserError: mis, bsdf or light, and not with the direct
// integrator (Mitsuba's `direct` has emitter_samples and bsdf_samples for that).
void check_strategy_option(const std::string& name, const Scene& scene);

// The sampler a render uses: settings.sampler (--sampler), else the scene's <sampler>, else
// kDefaultSampler.
inline SamplerKind resolve_sampler(const RenderSettings& settings, const Scene& scene) {
  return settings.sampler.value_or(scene.sampler.value_or(kDefaultSampler));
}

RenderOutput render_scene(const Scene& scene, const RenderSettings& settings,
                          const ProgressFn& progress = {});

}  // namespace darkroom
