// Light sampling for next-event estimation: area emitters (emissive shapes), point and spot
// lights, directional lights and the environment map, chosen half in proportion to power and
// half uniformly (or, LightSelection::Uniform, all alike as Mitsuba 3 chooses its emitters), with
// the solid-angle pdfs MIS needs.
//
// The constant background (<background>, Mitsuba's `constant`) is not among them, as in Cycles
// 3.4 (which leaves a world that does not vary over directions out of its light distribution):
// its radiance is the same from every direction, so BSDF sampling alone draws directions in
// proportion to what it reflects (f cos theta), which uniform sampling of the sphere never beats,
// and each light sample spent on it is one the other lights lose. BSDF-sampled rays that escape
// collect it with full weight. Only Mitsuba's `direct` integrator with bsdf_samples 0, which
// takes no BSDF samples, samples it uniformly over the sphere as a light. Measured at 128^2, MIS,
// Sobol, error of one render at 16, 64 and 256 spp (tools/bench_error_per_sample.sh,
// docs/performance.md): torrey's box under its background -16 to -19% in direct light, -24 to
// -27% at depth 8; veach_mis (a faint constant background, four sphere lights) -11%, -18%, +5%.
//
// Power estimates (luminance, W): area pi Le A; point 4 pi I; spot I times the falloff's solid
// angle; projector projector_power; and for the lights at infinity, what crosses the disk of
// the scene's bounding sphere (radius R, as pbrt and Mitsuba do): directional pi R^2 E, constant
// (when light-sampled) pi R^2 4 pi Le, envmap pi R^2 times the integral of its luminance over the
// sphere.
#pragma once

#include <array>
#include <vector>

#include "renderer/scene.h"

namespace darkroom {

struct LightSample {
  V3f wi{0, 0, 0};     // unit direction from the reference point to the light
  float distance = 0;  // to the sampled point (unused when infinite)
  V3f point{0, 0, 0}, normal{0, 0, 0};  // on the light (normal unused for point lights)
  Color radiance{0};   // Le arriving at the reference point (I / d^2 for a point light)
  float pdf = 0;       // solid angle density including the light choice; choice prob. if delta
  bool delta = false;
  bool infinite = false;  // at infinity (background, env map, directional): shadow ray unbounded
  int shape = -1;         // the emissive shape sampled, or -1
};

// What a ray leaving the scene collects from one light at infinity, with the density with which
// light sampling would have chosen that direction (0 when it is not light-sampled).
struct EscapedLight {
  Color radiance{0};
  float pdf = 0;
};

// How a light sample picks its light; both have the same expectation. Power (the default) is
// the mix of power and uniform described below. Uniform gives every light the same chance, as
// Mitsuba 3 does when no emitter sets a sampling_weight: the noise is then Mitsuba's, which its
// render tests (variance taken from Mitsuba's reference) assume.
enum class LightSelection { Power, Uniform };

class LightSet {
 public:
  explicit LightSet(const Scene& scene, LightSelection selection = LightSelection::Power);
  bool empty() const { return lights_.empty(); }
  std::size_t size() const { return lights_.size(); }

  // Samples a light and a point on it as seen from ref. pdf == 0 means no contribution.
  LightSample sample(const V3f& ref, float u_select, const V2f& u) const;
  // Density (solid angle, including the light choice) with which sample() from ref would have
  // produced the point `on_light` of emissive shape `shape` (on its triangle `primitive`, for a
  // mesh: near a large triangle it is sampled by solid angle, spherical_triangle.h).
  float pdf(int shape, std::uint32_t primitive, const V3f& ref,
            const SurfacePoint& on_light) const;
  // The background and the env map along direction d (unit), each with its light-sampling pdf
  // (0 for the background but under `direct` without BSDF samples).
  std::array<EscapedLight, 2> escaped(const V3f& d) const;
  // Probability of choosing light i (for tests).
  float choice_probability(std::size_t i) const { return pmf_[i]; }

 private:
  enum class Kind { Shape, Point, Spot, Directional, Background, Envmap, Projector };
  struct Light {
    Kind kind = Kind::Shape;
    int index = -1;  // into scene.shapes / point_lights / spot_ / directional_ / projectors
    std::vector<float> triangle_cdf;  // meshes: cumulative triangle areas, normalised
    float area = 0;
    std::vector<V3f> triangle_normals;  // meshes: unit geometric normals (flip applied)
    std::vector<float> triangle_longest_edge2;  // meshes: for the solid-angle rule
  };
  static bool at_infinity(Kind kind);
  LightSample sample_shape(const Light& light, const V3f& ref, const V2f& u) const;
  LightSample sample_mesh_triangle(const Light& light, const TriangleMesh& mesh, const V3f& ref,
                                   const V2f& u) const;
  const Scene& scene_;
  std::vector<Light> lights_;
  std::vector<float> cdf_;  // cumulative light choice probabilities
  std::vector<float> pmf_;
  std::vector<int> shape_light_;  // shape index -> light index or -1
  int background_light_ = -1, envmap_light_ = -1;
};

// Centre and radius of a sphere around every shape (radius 0 for an empty scene).
void scene_bounding_sphere(const Scene& scene, V3f& center, float& radius);

}  // namespace darkroom
