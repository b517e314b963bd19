// Raw Embree throughput on the path tracer's own rays: record every ray of `spp` samples per
// pixel (camera, bounce and shadow rays), then replay them through rtcIntersect1 / rtcOccluded1
// alone, in parallel. Paths/s of a real render divided by this shows the time spent elsewhere.
#pragma once

#include <cstdint>

#include "renderer/scene.h"

namespace darkroom {

struct EmbreeBenchResult {
  std::uint64_t intersect_rays = 0, occluded_rays = 0;
  double intersect_per_second = 0, occluded_per_second = 0, all_per_second = 0;
};

EmbreeBenchResult bench_embree(const Scene& scene, std::int64_t spp, std::uint32_t seed,
                               int max_depth, SamplerKind sampler);

}  // namespace darkroom
