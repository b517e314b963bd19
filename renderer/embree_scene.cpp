#include "renderer/embree_scene.h"

#include <embree3/rtcore.h>

#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <mutex>

#include "common/error.h"

namespace darkroom {

struct EmbreeScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<RTCScene> group_scenes;  // one per Scene::shape_groups entry
  // Per shape: whether its object space is world space (p_object = p, no transform per hit).
  std::vector<bool> object_is_world;
  std::atomic<std::int64_t> bytes{0}, peak_bytes{0};
  std::mutex error_mutex;
  std::string first_error;  // Embree's callback cannot throw through C code: remembered here
};

namespace {

void embree_error(void* user, RTCError code, const char* message) {
  auto* impl = static_cast<EmbreeScene::Impl*>(user);
  std::lock_guard<std::mutex> lock(impl->error_mutex);
  if (impl->first_error.empty())
    impl->first_error = fmt::format("Embree error {}: {}", int(code), message ? message : "");
}

// Embree's memory monitor, called from its building threads before (post false) each allocation
// and after each release.
bool count_bytes(void* user, ssize_t bytes, bool /*post*/) {
  auto* impl = static_cast<EmbreeScene::Impl*>(user);
  const std::int64_t now = impl->bytes.fetch_add(bytes) + bytes;
  std::int64_t peak = impl->peak_bytes.load();
  while (now > peak && !impl->peak_bytes.compare_exchange_weak(peak, now)) {
  }
  return true;  // never refuse: running out of memory is the allocator's error to report
}

// Disks, cylinders and SDF grids are Embree user geometry: one primitive each for the first two,
// one per voxel the surface crosses for a grid, intersected in double by shape/disk.cpp,
// shape/cylinder.cpp and shape/sdf_grid.cpp. The user pointer is the Shape (Scene::shapes does
// not move while the EmbreeScene lives).
bool intersect_analytic(const Shape& shape, unsigned primitive, const V3f& o, const V3f& d,
                        float t_max, float& t) {
  if (const auto* disk = std::get_if<Disk>(&shape.geometry))
    return intersect_disk(*disk, o, d, t_max, t);
  if (const auto* sdf = std::get_if<SdfGrid>(&shape.geometry))
    return intersect_sdf_voxel(*sdf, primitive, o, d, t_max, t);
  return intersect_cylinder(std::get<Cylinder>(shape.geometry), o, d, t_max, t);
}

bool is_user_geometry(const Shape& shape) {
  return std::holds_alternative<Disk>(shape.geometry) ||
         std::holds_alternative<Cylinder>(shape.geometry) ||
         std::holds_alternative<SdfGrid>(shape.geometry);
}

void analytic_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& shape = *static_cast<const Shape*>(args->geometryUserPtr);
  V3f lo, hi;
  if (const auto* disk = std::get_if<Disk>(&shape.geometry)) {
    disk_bounds(*disk, lo, hi);
  } else if (const auto* sdf = std::get_if<SdfGrid>(&shape.geometry)) {
    sdf_voxel_bounds(*sdf, args->primID, lo, hi);
  } else {
    cylinder_bounds(std::get<Cylinder>(shape.geometry), lo, hi);
  }
  // A little margin for float rounding of the bounds themselves.
  const V3f pad = (hi - lo) * 1e-6f + V3f(1e-6f);
  args->bounds_o->lower_x = lo.x - pad.x;
  args->bounds_o->lower_y = lo.y - pad.y;
  args->bounds_o->lower_z = lo.z - pad.z;
  args->bounds_o->upper_x = hi.x + pad.x;
  args->bounds_o->upper_y = hi.y + pad.y;
  args->bounds_o->upper_z = hi.z + pad.z;
}

// Both callbacks take N rays (1 from rtcIntersect1 / rtcOccluded1, 16 from the camera rays'
// packets), each lane on its own as in the single-ray case.
V3f lane_origin(RTCRayN* rays, unsigned n, unsigned k) {
  return V3f(RTCRayN_org_x(rays, n, k), RTCRayN_org_y(rays, n, k), RTCRayN_org_z(rays, n, k));
}
V3f lane_direction(RTCRayN* rays, unsigned n, unsigned k) {
  return V3f(RTCRayN_dir_x(rays, n, k), RTCRayN_dir_y(rays, n, k), RTCRayN_dir_z(rays, n, k));
}

void analytic_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& shape = *static_cast<const Shape*>(args->geometryUserPtr);
  const unsigned n = args->N;
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, n);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, n);
  for (unsigned k = 0; k < n; ++k) {
    if (!args->valid[k]) continue;
    float t = 0;
    float& t_far = RTCRayN_tfar(rays, n, k);
    if (!intersect_analytic(shape, args->primID, lane_origin(rays, n, k), lane_direction(rays, n, k),
                            t_far, t) ||
        t <= RTCRayN_tnear(rays, n, k))
      continue;
    t_far = t;
    RTCHitN_u(hits, n, k) = RTCHitN_v(hits, n, k) = 0;
    // surface() computes the normal.
    RTCHitN_Ng_x(hits, n, k) = RTCHitN_Ng_y(hits, n, k) = RTCHitN_Ng_z(hits, n, k) = 0;
    RTCHitN_primID(hits, n, k) = args->primID;
    RTCHitN_geomID(hits, n, k) = args->geomID;
    RTCHitN_instID(hits, n, k, 0) = args->context->instID[0];
  }
}

void analytic_occluded(const RTCOccludedFunctionNArguments* args) {
  const auto& shape = *static_cast<const Shape*>(args->geometryUserPtr);
  const unsigned n = args->N;
  RTCRayN* rays = args->ray;
  for (unsigned k = 0; k < n; ++k) {
    if (!args->valid[k]) continue;
    float t = 0;
    float& t_far = RTCRayN_tfar(rays, n, k);
    if (intersect_analytic(shape, args->primID, lane_origin(rays, n, k), lane_direction(rays, n, k),
                           t_far, t) &&
        t > RTCRayN_tnear(rays, n, k))
      t_far = -std::numeric_limits<float>::infinity();
  }
}

// The Embree geometry of a mesh, sphere, disk, cylinder or SDF grid (not of an InstancedShape
// record).
RTCGeometry new_shape_geometry(RTCDevice device, const Shape& shape) {
  RTCGeometry geometry = nullptr;
  if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
    geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Shared, not copied: the mesh stays in the Scene while Embree traces it, and its
    // positions' allocator pads them for Embree's 16-byte loads (scene.h).
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               mesh->positions.data(), 0, sizeof(V3f), mesh->positions.size());
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                               mesh->indices.data(), 0, 3 * sizeof(std::uint32_t),
                               mesh->triangle_count());
  } else if (is_user_geometry(shape)) {
    geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
    const auto* sdf = std::get_if<SdfGrid>(&shape.geometry);
    rtcSetGeometryUserPrimitiveCount(geometry, sdf ? unsigned(sdf->grid->voxels.size()) : 1u);
    rtcSetGeometryUserData(geometry, const_cast<Shape*>(&shape));
    rtcSetGeometryBoundsFunction(geometry, analytic_bounds, nullptr);
    rtcSetGeometryIntersectFunction(geometry, analytic_intersect);
    rtcSetGeometryOccludedFunction(geometry, analytic_occluded);
  } else {
    const auto& sphere = std::get<Sphere>(shape.geometry);
    geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
    if (!v) fail("Embree: cannot allocate a sphere");
    v[0] = sphere.center.x;
    v[1] = sphere.center.y;
    v[2] = sphere.center.z;
    v[3] = sphere.radius;
  }
  rtcCommitGeometry(geometry);
  return geometry;
}

RTCScene new_scene(RTCDevice device) {
  RTCScene scene = rtcNewScene(device);
  // Robust traversal: no missed hits on shared triangle edges (the Cornell box's corners).
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  return scene;
}

void attach(RTCScene scene, RTCGeometry geometry, int id) {
  rtcAttachGeometryByID(scene, geometry, unsigned(id));
  rtcReleaseGeometry(geometry);
}

}  // namespace

EmbreeScene::EmbreeScene(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    fail("cannot create the Embree device (error {})", int(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(impl_->device, embree_error, impl_.get());
  rtcSetDeviceMemoryMonitorFunction(impl_->device, count_bytes, impl_.get());
  // A shapegroup is one scene of its own, committed once, with its shapes' indices as IDs.
  for (const ShapeGroup& group : scene.shape_groups) {
    impl_->group_scenes.push_back(new_scene(impl_->device));
    for (std::size_t m = 0; m < group.shapes.size(); ++m)
      attach(impl_->group_scenes.back(), new_shape_geometry(impl_->device, group.shapes[m]),
             int(m));
    rtcCommitScene(impl_->group_scenes.back());
  }
  // Geometry IDs are shape indices; an instance takes its first record's index, so a hit's
  // shape is instID + geomID.
  impl_->scene = new_scene(impl_->device);
  for (const Shape& shape : scene.shapes)
    impl_->object_is_world.push_back(shape.world_to_object == M44f());
  for (std::size_t i = 0; i < scene.shapes.size(); ++i)
    if (!std::holds_alternative<InstancedShape>(scene.shapes[i].geometry))
      attach(impl_->scene, new_shape_geometry(impl_->device, scene.shapes[i]), int(i));
  for (const Instance& instance : scene.instances) {
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(geometry, impl_->group_scenes[instance.group]);
    // Imath's row-vector matrix: rows 0-2 are the images of the axes, row 3 the translation,
    // which is Embree's column-major 3x4 read column by column.
    float xfm[12];
    for (int row = 0; row < 4; ++row)
      for (int k = 0; k < 3; ++k) xfm[3 * row + k] = instance.to_world[row][k];
    rtcSetGeometryTransform(geometry, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
    rtcCommitGeometry(geometry);
    attach(impl_->scene, geometry, instance.first_shape);
  }
  rtcCommitScene(impl_->scene);
  if (!impl_->first_error.empty()) fail("{}", impl_->first_error);
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  build_cpu_seconds_ = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
}

std::int64_t EmbreeScene::bvh_bytes() const { return impl_->bytes.load(); }
std::int64_t EmbreeScene::bvh_peak_bytes() const { return impl_->peak_bytes.load(); }

EmbreeScene::~EmbreeScene() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  for (RTCScene group : impl_->group_scenes) rtcReleaseScene(group);
  if (impl_->device) rtcReleaseDevice(impl_->device);
}

bool EmbreeScene::intersect(const V3f& o, const V3f& d, float t_max, RayHit& hit) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = o.x;
  rh.ray.org_y = o.y;
  rh.ray.org_z = o.z;
  rh.ray.dir_x = d.x;
  rh.ray.dir_y = d.y;
  rh.ray.dir_z = d.z;
  rh.ray.tnear = 0;  // origins are offset off the surface instead (offset_ray_origin)
  rh.ray.tfar = t_max;
  rh.ray.time = 0;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  hit.shape = int(rh.hit.geomID);
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) hit.shape += int(rh.hit.instID[0]);
  hit.primitive = rh.hit.primID;
  hit.u = rh.hit.u;
  hit.v = rh.hit.v;
  hit.t = rh.ray.tfar;
  return true;
}

void EmbreeScene::intersect_packet(int count, const V3f* o, const V3f* d, const float* t_max,
                                   PacketHit* hits) const {
  assert(count >= 1 && count <= kPacketSize);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacketSize];
  for (int k = 0; k < kPacketSize; ++k) {
    const int from = k < count ? k : 0;  // idle lanes hold a copy of lane 0, masked off
    valid[k] = k < count ? -1 : 0;
    rh.ray.org_x[k] = o[from].x;
    rh.ray.org_y[k] = o[from].y;
    rh.ray.org_z[k] = o[from].z;
    rh.ray.dir_x[k] = d[from].x;
    rh.ray.dir_y[k] = d[from].y;
    rh.ray.dir_z[k] = d[from].z;
    rh.ray.tnear[k] = 0;
    rh.ray.tfar[k] = t_max[from];
    rh.ray.time[k] = 0;
    rh.ray.mask[k] = 0xffffffffu;
    rh.ray.id[k] = unsigned(k);
    rh.ray.flags[k] = 0;
    rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, impl_->scene, &context, &rh);
  for (int k = 0; k < count; ++k) {
    PacketHit& out = hits[k];
    out.found = rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    if (!out.found) continue;
    out.hit.shape = int(rh.hit.geomID[k]);
    if (rh.hit.instID[0][k] != RTC_INVALID_GEOMETRY_ID) out.hit.shape += int(rh.hit.instID[0][k]);
    out.hit.primitive = rh.hit.primID[k];
    out.hit.u = rh.hit.u[k];
    out.hit.v = rh.hit.v[k];
    out.hit.t = rh.ray.tfar[k];
  }
}

bool EmbreeScene::occluded(const V3f& o, const V3f& d, float t_max) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay ray;
  ray.org_x = o.x;
  ray.org_y = o.y;
  ray.org_z = o.z;
  ray.dir_x = d.x;
  ray.dir_y = d.y;
  ray.dir_z = d.z;
  ray.tnear = 0;
  ray.tfar = t_max;
  ray.time = 0;
  ray.mask = 0xffffffffu;
  ray.id = 0;
  ray.flags = 0;
  rtcOccluded1(impl_->scene, &context, &ray);
  return ray.tfar < 0;  // Embree sets tfar = -inf on a hit
}

SurfacePoint EmbreeScene::surface(const RayHit& hit, const V3f& o, const V3f& d) const {
  const Shape& shape = scene_.shapes[hit.shape];
  SurfacePoint sp;
  if (const auto* placed = std::get_if<InstancedShape>(&shape.geometry)) {
    // Found in the group's space along the ray taken there (t is the same parameter: the
    // direction is not renormalised), then taken to world, normals by the inverse transpose.
    const Instance& instance = scene_.instances[placed->instance];
    const Shape& member = scene_.shape_groups[instance.group].shapes[placed->member];
    sp = geometry_surface(member, hit, transform_point(instance.world_to_group, o),
                          transform_vector(instance.world_to_group, d));
    const M44f normal_to_world = instance.world_to_group.transposed();
    sp.p = transform_point(instance.to_world, sp.p);
    sp.dpdu = transform_vector(instance.to_world, sp.dpdu);
    sp.dpdv = transform_vector(instance.to_world, sp.dpdv);
    V3f ng, ns;
    normal_to_world.multDirMatrix(sp.ng, ng);
    normal_to_world.multDirMatrix(sp.ns, ns);
    sp.ng = normalize(ng);
    sp.ns = normalize(ns);
    // A non-uniform scale can tilt a grazing shading normal past the surface: keep it on the
    // side of ng, as mesh_surface does.
    if (dot(sp.ns, sp.ng) < 0) sp.ns = -sp.ns;
  } else {
    sp = geometry_surface(shape, hit, o, d);
  }
  sp.p_object = impl_->object_is_world[std::size_t(hit.shape)]
                   ? sp.p
                   : transform_point(shape.world_to_object, sp.p);
  return sp;
}

SurfacePoint EmbreeScene::geometry_surface(const Shape& shape, const RayHit& hit, const V3f& o,
                                           const V3f& d) const {
  if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry))
    return mesh_surface(*mesh, hit.primitive, hit.u, hit.v, shape.flip_normals);
  if (is_user_geometry(shape)) {
    const V3f p(float(o.x + double(hit.t) * d.x), float(o.y + double(hit.t) * d.y),
                float(o.z + double(hit.t) * d.z));
    if (const auto* disk = std::get_if<Disk>(&shape.geometry))
      return disk_surface(*disk, p, shape.flip_normals);
    if (const auto* sdf = std::get_if<SdfGrid>(&shape.geometry))
      return sdf_grid_surface(*sdf, p, shape.flip_normals);
    return cylinder_surface(std::get<Cylinder>(shape.geometry), p, shape.flip_normals);
  }
  // Embree solves the sphere quadratic in float, whose roots lose precision on short chords
  // (error ~ eps r^2 / chord); re-solve it in double and take the root nearest Embree's.
  const auto& sphere = std::get<Sphere>(shape.geometry);
  double oc[3] = {double(o.x) - sphere.center.x, double(o.y) - sphere.center.y,
                  double(o.z) - sphere.center.z};
  double dd[3] = {d.x, d.y, d.z};
  double a = dd[0] * dd[0] + dd[1] * dd[1] + dd[2] * dd[2];
  double b = oc[0] * dd[0] + oc[1] * dd[1] + oc[2] * dd[2];
  double c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - double(sphere.radius) * sphere.radius;
  double disc = b * b - a * c;
  double t = hit.t;
  if (disc >= 0 && a > 0) {
    // Numerically stable roots (no cancellation): q = -(b + sign(b) sqrt(disc)).
    double q = -(b + std::copysign(std::sqrt(disc), b));
    double t0 = q / a, t1 = q != 0 ? c / q : t0;
    t = std::fabs(t0 - hit.t) < std::fabs(t1 - hit.t) ? t0 : t1;
  }
  V3f p(float(o.x + t * dd[0]), float(o.y + t * dd[1]), float(o.z + t * dd[2]));
  return sphere_surface(sphere, p, shape.flip_normals);
}

}  // namespace darkroom
