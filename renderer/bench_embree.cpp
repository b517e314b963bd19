#include "renderer/bench_embree.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <atomic>
#include <chrono>

#include "common/parallel.h"
#include "renderer/integrator.h"

namespace darkroom {

EmbreeBenchResult bench_embree(const Scene& scene, std::int64_t spp, std::uint32_t seed,
                               int max_depth, SamplerKind sampler) {
  EmbreeScene embree(scene);
  LightSet lights(scene);
  std::vector<RecordedRay> rays;
  PathSettings settings;
  settings.max_depth = max_depth;
  PathContext context{scene, embree, lights, settings, &rays};
  const Camera& camera = scene.camera;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x)
      for (std::int64_t j = 0; j < spp; ++j) {
        Sampler rng(sampler, seed, std::uint64_t(y) * camera.width + x, std::uint64_t(j));
        V3f o, d;
        const V2f in_pixel = rng.next_2d();
        camera_ray(camera, x + in_pixel.x, y + in_pixel.y, o, d);
        trace_path(context, o, d, rng);
      }
  std::vector<RecordedRay> primary, shadow;
  for (const RecordedRay& r : rays) (r.shadow ? shadow : primary).push_back(r);
  rays.clear();
  rays.shrink_to_fit();

  auto replay = [&](const std::vector<RecordedRay>& list, bool occlusion) {
    std::atomic<std::uint64_t> hits{0};  // keeps the calls from being optimised away
    auto start = std::chrono::steady_clock::now();
    parallel_for_rows(
        int(list.size()),
        [&](int begin, int end) {
          _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
          _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
          std::uint64_t local = 0;
          RayHit hit;
          for (int i = begin; i < end; ++i) {
            const RecordedRay& r = list[i];
            local += occlusion ? embree.occluded(r.origin, r.direction, r.t_max)
                               : embree.intersect(r.origin, r.direction, r.t_max, hit);
          }
          hits += local;
        },
        4096);
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::pair<double, std::uint64_t>(seconds, hits.load());
  };
  auto [t_intersect, h1] = replay(primary, false);
  auto [t_occluded, h2] = replay(shadow, true);
  (void)h1;
  (void)h2;
  EmbreeBenchResult result;
  result.intersect_rays = primary.size();
  result.occluded_rays = shadow.size();
  result.intersect_per_second = t_intersect > 0 ? double(primary.size()) / t_intersect : 0;
  result.occluded_per_second = t_occluded > 0 ? double(shadow.size()) / t_occluded : 0;
  double total = t_intersect + t_occluded;
  result.all_per_second = total > 0 ? double(primary.size() + shadow.size()) / total : 0;
  return result;
}

}  // namespace darkroom
