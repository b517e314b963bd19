// The scene's geometry in Embree 3: one device (errors reported through its callback), one
// robust scene, a triangle geometry per mesh and Embree's native spheres (refined analytically
// by sphere_surface). Geometry IDs are shape indices. A shapegroup is a scene of its own, placed
// by one Embree instance per <instance> (one level, as Mitsuba allows).
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "renderer/scene.h"

namespace darkroom {

struct RayHit {
  int shape = -1;
  std::uint32_t primitive = 0;
  float u = 0, v = 0, t = 0;
};

// A packet ray's result: whether it hit, and where.
struct PacketHit {
  bool found = false;
  RayHit hit;
};

class EmbreeScene {
 public:
  explicit EmbreeScene(const Scene& scene);  // UserError when Embree reports an error
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Nearest hit along o + t d, t in (0, t_max); false on a miss.
  bool intersect(const V3f& o, const V3f& d, float t_max, RayHit& hit) const;
  // intersect() for up to kPacketSize rays at once, through Embree's 16-wide packet kernel:
  // for coherent rays (camera rays of neighbouring pixels) ~4x the single-ray throughput.
  // Each lane's hit is the single-ray one (a sphere's t may differ in its last bits: surface()
  // re-solves it from the ray, which leaves a difference only at the rarest grazing hits),
  // except where two surfaces tie exactly in t (overlapping coplanar faces), which the
  // traversal order, and so the packet's other lanes, may decide; render_scene therefore forms
  // packets by a fixed rule.
  static constexpr int kPacketSize = 16;
  void intersect_packet(int count, const V3f* o, const V3f* d, const float* t_max,
                        PacketHit* hits) const;
  // True when anything lies along o + t d, t in (0, t_max).
  bool occluded(const V3f& o, const V3f& d, float t_max) const;

  // The surface at a hit.
  SurfacePoint surface(const RayHit& hit, const V3f& o, const V3f& d) const;

  double build_seconds() const { return build_seconds_; }
  double build_cpu_seconds() const { return build_cpu_seconds_; }  // process CPU, all threads
  // What Embree holds once built (BVHs and its copies of geometry; the meshes' own arrays, which
  // it traces in place, are the Scene's), and the most it held while building: its memory
  // monitor's count.
  std::int64_t bvh_bytes() const;
  std::int64_t bvh_peak_bytes() const;

  struct Impl;  // Embree handles (public only so the C error callback can name it)

 private:
  // The surface of a mesh, sphere, disk or cylinder in the space of o and d (surface() adds
  // instance transforms and the object-space point).
  SurfacePoint geometry_surface(const Shape& shape, const RayHit& hit, const V3f& o,
                                const V3f& d) const;
  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
  double build_seconds_ = 0, build_cpu_seconds_ = 0;
};

}  // namespace darkroom
