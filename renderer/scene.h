// The scene model the parser builds and the renderer reads: plain structs, shapes in a variant.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "renderer/bsdf/bsdf.h"
#include "renderer/emitter/directional.h"
#include "renderer/emitter/envmap.h"
#include "renderer/emitter/projector.h"
#include "renderer/emitter/spot.h"
#include "renderer/math.h"
#include "renderer/pixel_filter.h"
#include "renderer/sampler.h"
#include "renderer/shape/sdf_grid.h"

namespace darkroom {

// Allocates 16 bytes more than asked: Embree reads a vertex buffer it shares (embree_scene.cpp)
// with 16-byte loads, the last vertex's included, so 4 bytes past the last V3f must be ours.
template <typename T>
struct EmbreePaddedAllocator {
  using value_type = T;
  EmbreePaddedAllocator() = default;
  template <typename U>
  EmbreePaddedAllocator(const EmbreePaddedAllocator<U>&) {}
  static_assert(alignof(T) <= __STDCPP_DEFAULT_NEW_ALIGNMENT__);
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T) + 16)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p); }
  template <typename U>
  bool operator==(const EmbreePaddedAllocator<U>&) const { return true; }
};

// Triangles in world space. normals and uvs are per vertex and may be empty. Embree traces
// positions and indices where they are (no copy).
struct TriangleMesh {
  std::vector<V3f, EmbreePaddedAllocator<V3f>> positions;
  std::vector<V3f> normals;
  std::vector<V2f> uvs;
  std::vector<std::uint32_t> indices;  // three per triangle, counter-clockwise = front
  std::vector<MeshAttribute> attributes;  // a PLY file's vertex_* and face_* (texture/)
  std::size_t triangle_count() const { return indices.size() / 3; }
};

struct Sphere {
  V3f center{0, 0, 0};
  float radius = 1;
  // The world images of its frame's axes (unit): where Mitsuba's uv (phi, theta) are measured,
  // so that a rotated sphere's texture turns with it.
  V3f axis_x{1, 0, 0}, axis_y{0, 1, 0}, axis_z{0, 0, 1};
};

// Mitsuba's disk: the unit disk at z = 0 of its frame under to_world. Circular when to_world is
// a similarity (center, normal = to_world's +z, radius); any other affine to_world (Mitsuba
// allows them) makes an ellipse, whose points are tested in the unit disk's space (to_object);
// its normal is then the inverse transpose's image of +z.
struct Disk {
  V3f center{0, 0, 0};
  V3f normal{0, 0, 1};  // front side, unit
  V3f x_axis{1, 0, 0};  // the frame's x, where u's angle starts
  float radius = 1;
  bool circular = true;
  M44f to_world, to_object;  // the unit disk <-> world (row vectors); for !circular
};

// Mitsuba's cylinder: the open tube (no caps) that its to_world makes of the unit one (radius 1
// around +z, 0 <= z <= 1; p0, p1 and radius are a transform applied first), normals outward.
// Circular when its cross-sections are circles perpendicular to the axis (to_world rotates,
// translates and scales its x and y alike): the tube of `radius` around p0 -> p1, intersected
// in world space. Any other affine to_world (Mitsuba allows them: elliptic or oblique tubes) is
// intersected in the unit tube's space, as Mitsuba does.
struct Cylinder {
  V3f p0{0, 0, 0};
  V3f axis{0, 0, 1};  // unit, p0 -> p1
  V3f x_axis{1, 0, 0}, y_axis{0, 1, 0};  // unit; u's angle starts at x_axis, turns to y_axis
  float length = 1, radius = 1;
  bool circular = true;
  M44f to_world, to_object;  // the unit tube <-> world (row vectors); for !circular
};

// A shape of a <shapegroup> placed by an <instance>: the geometry is the group's member
// (Scene::shape_groups[...].shapes[member], in the group's space, traced through an Embree
// instance), Scene::instances[instance] takes it to world space.
struct InstancedShape {
  int instance = -1;
  int member = -1;
};

using ShapeGeometry = std::variant<TriangleMesh, Sphere, Disk, Cylinder, SdfGrid, InstancedShape>;

struct Shape {
  ShapeGeometry geometry;
  int bsdf = -1;              // index into Scene::bsdfs
  bool flip_normals = false;  // Mitsuba's flipNormals: the front side is the other one
  Color emission{0};          // area emitter radiance (front side only, as Mitsuba)...
  std::optional<Texture> emission_texture;  // ...or this texture at the point's uv (emission: its mean)
  M44f world_to_object;       // its to_world undone: where solid textures (marble) look
  bool emissive() const { return !is_black(emission); }
};

// Mitsuba's shapegroup: its shapes in the group's own space, stored (and given a BVH) once
// however many instances place it. Its shapes never emit (the parser refuses it).
struct ShapeGroup {
  std::vector<Shape> shapes;
};

// Mitsuba's instance: a shapegroup under an affine to_world. Scene::shapes holds one
// InstancedShape record per member, at first_shape + member, so a shape index names an
// instanced shape as it would name its flattened copy.
struct Instance {
  int group = -1;  // into Scene::shape_groups
  M44f to_world, world_to_group;
  int first_shape = -1;
};

struct PointLight {
  V3f position{0, 0, 0};
  Color intensity{1};  // W/sr
};

// A pinhole camera looking down +z of its local frame, +y up and +x to the image's left
// (Mitsuba's convention, so lookAt scenes show the same picture); or Mitsuba's orthographic
// camera (sensor/orthographic.h), whose film is the local rectangle [-1, 1] x [-1/aspect,
// 1/aspect] that to_world (its scale too) places.
struct Camera {
  enum class Projection { Perspective, Orthographic } projection = Projection::Perspective;
  M44f to_world;  // Imath row-vector convention
  float tan_half_x = 1, tan_half_y = 1;  // perspective only
  int width = 256, height = 256;
  // Mitsuba's clip planes, distances along the view axis (0 and infinity: no clipping).
  float near_clip = 0, far_clip = kInfinity;
  V2f principal_point_offset{0, 0};  // in film widths and heights, added to the film position
};

// The scene's <integrator>: Mitsuba's `path`, or `direct` (direct_integrator.cpp).
struct IntegratorSettings {
  enum class Type { Path, Direct } type = Type::Path;
  int rr_depth = 5;            // path: Russian roulette from this depth on (Mitsuba's default)
  bool hide_emitters = false;  // emitters (and the background) not seen by camera rays
  int emitter_samples = 1;     // direct: light samples per hit, MIS-combined with...
  int bsdf_samples = 1;        // ...these BSDF samples (Mitsuba's shading_samples default 1)
};

struct Scene {
  IntegratorSettings integrator;
  Camera camera;
  std::vector<Bsdf> bsdfs;
  std::vector<Shape> shapes;
  std::vector<ShapeGroup> shape_groups;
  std::vector<Instance> instances;
  std::vector<PointLight> point_lights;
  std::vector<SpotLight> spot_lights;
  std::vector<DirectionalLight> directional_lights;
  std::vector<ProjectorLight> projectors;
  // Radiance of rays that leave the scene: a constant (Mitsuba's `constant`, torrey's
  // <background>) plus an optional environment map.
  Color background{0};
  std::shared_ptr<const EnvironmentMap> envmap;
  PixelFilter filter;  // the film's <rfilter> (pixel_filter.h), with its sampling table
  std::int64_t sample_count = 4;  // the sampler's sampleCount (Mitsuba's default 4): default --spp
  int max_depth = -1;             // Mitsuba's: 1 = emitters seen directly, -1 = unbounded
  std::optional<SamplerKind> sampler;  // what the file's <sampler> maps to; unset without one
  std::vector<std::string> warnings;  // "file:line: ..." for everything mapped approximately
  std::string hash;                   // of the XML, every file it references and the -D values
};

// Camera ray through film position (fx, fy) in pixels, (0, 0) the top-left corner; it starts
// on the near clip plane.
void camera_ray(const Camera& camera, float fx, float fy, V3f& origin, V3f& direction);
// How far the camera ray of unit direction d, started on the near plane, may go: to the far
// clip plane.
float camera_ray_length(const Camera& camera, const V3f& direction);

// A point on a surface, as the integrator needs it.
struct SurfacePoint {
  V3f p;
  V3f ng;  // geometric normal of the front side
  V3f ns;  // shading normal, on the side of ng
  V2f uv;
  // Mitsuba's dp_du and dp_dv: the position's derivatives along the uv parameterisation (for a
  // mesh without uvs, Duff et al.'s basis around the face normal), world space. The shading
  // frame's tangent (shading_frame.h) and bump maps follow them.
  V3f dpdu{0, 0, 0}, dpdv{0, 0, 0};
  V3f p_object{0, 0, 0};  // p in the shape's object space (EmbreeScene::surface fills it)
  MeshAttributeSite mesh_site;  // on a mesh with attributes: where they are read
  TextureCoords texture_coords() const {
    TextureCoords t(uv, p_object);
    t.mesh = mesh_site;
    return t;
  }
};

// What an emitting shape sends from its front side at sp (emitted_radiance) or at uv.
inline Color emitted_radiance(const Shape& shape, const V2f& uv) {
  return shape.emission_texture ? eval_texture(*shape.emission_texture, uv) : shape.emission;
}
inline Color emitted_radiance(const Shape& shape, const SurfacePoint& sp) {
  return emitted_radiance(shape, sp.uv);
}

// The point of a triangle at barycentrics (u, v): interpolating the vertices is more accurate
// than origin + t * direction.
inline V3f mesh_point(const TriangleMesh& mesh, std::uint32_t triangle, float u, float v) {
  const std::uint32_t* idx = &mesh.indices[3 * std::size_t(triangle)];
  return mesh.positions[idx[0]] * (1 - u - v) + mesh.positions[idx[1]] * u +
         mesh.positions[idx[2]] * v;
}
// Surface at a hit: a triangle with Embree's barycentrics (u, v), or a sphere at a point near it.
SurfacePoint mesh_surface(const TriangleMesh& mesh, std::uint32_t triangle, float u, float v,
                          bool flip);
SurfacePoint sphere_surface(const Sphere& sphere, const V3f& near_point, bool flip);
// Disks and cylinders (shape/disk.cpp, shape/cylinder.cpp): the nearest hit t in (0, t_max)
// of o + t d, the surface at a point near it, and a point uniform in area for u in [0, 1)^2.
bool intersect_disk(const Disk& disk, const V3f& o, const V3f& d, float t_max, float& t);
SurfacePoint disk_surface(const Disk& disk, const V3f& near_point, bool flip);
SurfacePoint sample_disk(const Disk& disk, const V2f& u, bool flip);
// Mitsuba's disk under an affine to_world; nullopt when it is singular on the disk's plane.
std::optional<Disk> make_disk(const M44f& to_world);
float disk_area(const Disk& disk);
// A box around the disk (its circle or ellipse).
void disk_bounds(const Disk& disk, V3f& lo, V3f& hi);
bool intersect_cylinder(const Cylinder& cylinder, const V3f& o, const V3f& d, float t_max,
                        float& t);
SurfacePoint cylinder_surface(const Cylinder& cylinder, const V3f& near_point, bool flip);
SurfacePoint sample_cylinder(const Cylinder& cylinder, const V2f& u, bool flip);  // circular
// Mitsuba's cylinder under to_world (the unit tube placed by p0, p1 and radius, then to_world).
// nullopt when the transform is singular or p0 == p1 or radius <= 0.
std::optional<Cylinder> make_cylinder(const V3f& p0, const V3f& p1, float radius,
                                      const M44f& to_world);
// A box around the cylinder (its two end circles or ellipses).
void cylinder_bounds(const Cylinder& cylinder, V3f& lo, V3f& hi);
// Mitsuba 3's sdfgrid (shape/sdf_grid.h) at a point near a hit: normals, uv (0, 0).
SurfacePoint sdf_grid_surface(const SdfGrid& sdf, const V3f& near_point, bool flip);
float triangle_area(const TriangleMesh& mesh, std::uint32_t triangle);
float shape_area(const Shape& shape);

}  // namespace darkroom
