// The path tracer: iterative (never recursive, so no depth overflows the stack), next-event
// estimation on every light (lights.h) combined with BSDF sampling by multiple importance
// sampling (Veach 1997, ch. 9, power heuristic), Russian roulette after a few bounces.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/embree_scene.h"
#include "renderer/lights.h"
#include "renderer/sampler.h"
#include "renderer/scene.h"

namespace darkroom {

// Which estimators contribute direct light; MIS in production, the other two for the tests
// that hold the three against each other.
enum class LightStrategy {
  Mis,        // light sampling and BSDF sampling, power-heuristic weights
  BsdfOnly,   // emitters count only when a BSDF-sampled ray hits them (point lights are missed)
  LightOnly,  // emitters count only through light sampling (and when seen directly or via delta)
};

// The names render --strategy takes and darkroom:strategy stores: "mis", "bsdf", "light".
inline const char* strategy_name(LightStrategy strategy) {
  switch (strategy) {
    case LightStrategy::Mis: return "mis";
    case LightStrategy::BsdfOnly: return "bsdf";
    case LightStrategy::LightOnly: return "light";
  }
  return "mis";
}
inline std::optional<LightStrategy> parse_strategy_name(const std::string& name) {
  for (LightStrategy s : {LightStrategy::Mis, LightStrategy::BsdfOnly, LightStrategy::LightOnly})
    if (name == strategy_name(s)) return s;
  return std::nullopt;
}

struct PathSettings {
  int max_depth = -1;      // Mitsuba's meaning: path segments; 1 = emitters seen directly
  int roulette_depth = 5;  // Russian roulette from this depth on
  LightStrategy strategy = LightStrategy::Mis;
};

// A ray as traced, for replaying the same rays through Embree alone (bench_embree).
struct RecordedRay {
  V3f origin, direction;
  float t_max = 0;
  bool shadow = false;
};

struct PathContext {
  const Scene& scene;
  const EmbreeScene& embree;
  const LightSet& lights;
  PathSettings settings;
  std::vector<RecordedRay>* ray_log = nullptr;  // when set, every ray is appended (one thread only)
};

struct PathResult {
  Color radiance{0};
  Color albedo{0};      // first hit's reflectance (AOV)
  V3f normal{0, 0, 0};  // first hit's shading normal (AOV)
  std::uint64_t rays = 0;
};

// Radiance arriving along the camera ray o + t d (d unit) from the scene, by the scene's
// integrator: path tracing here, Mitsuba's `direct` in trace_direct. camera_hit: the camera
// ray's intersection when the caller traced it already (render_scene, in packets), else null.
PathResult trace_path(const PathContext& context, V3f o, V3f d, Sampler& rng,
                      const PacketHit* camera_hit = nullptr);
// Emitters seen along the ray plus light reflected once at its first hit (direct_integrator.cpp).
PathResult trace_direct(const PathContext& context, V3f o, V3f d, Sampler& rng,
                        const PacketHit* camera_hit);

// Whether the point `dist` along o + t d on light shape `light_shape` (-1: a point or spot
// light, or a light at infinity with dist = kInfinity) is unoccluded; counts the extra ray it
// may trace in `rays`.
bool light_visible(const PathContext& context, const V3f& o, const V3f& d, float dist,
                   int light_shape, std::uint64_t& rays);

}  // namespace darkroom
