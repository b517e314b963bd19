#include "renderer/lights.h"

#include <Imath/ImathBox.h>
#include <Imath/ImathBoxAlgo.h>

#include <algorithm>
#include <cmath>

#include "renderer/sampling.h"
#include "renderer/spherical_triangle.h"

namespace darkroom {

namespace {

std::size_t sample_cdf(const std::vector<float>& cdf, float u) {
  auto it = std::upper_bound(cdf.begin(), cdf.end(), u);
  return std::min<std::size_t>(it - cdf.begin(), cdf.size() - 1);
}

// Area pdf 1/A converted to solid angle at ref: d^2 / (A |cos theta_light|) (Veach thesis
// eq. 8.10).
float area_to_solid_angle(float pdf_area, const V3f& ref, const V3f& p, const V3f& n) {
  V3f d = p - ref;
  float dist2 = dot(d, d);
  float cos_l = std::fabs(dot(n, d)) / std::sqrt(dist2);
  return cos_l > 0 ? pdf_area * dist2 / cos_l : 0;
}

constexpr float kUniformSpherePdf = 1 / (4 * kPi);

// Barycentrics (u, v) of p, a point in the plane of triangle (p0, p1, p2), as mesh_point reads
// them: p = (1 - u - v) p0 + u p1 + v p2.
V2f triangle_barycentrics(const V3f& p0, const V3f& p1, const V3f& p2, const V3f& p) {
  const V3f e1 = p1 - p0, e2 = p2 - p0, d = p - p0;
  const float d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2);
  const float d1 = dot(d, e1), d2 = dot(d, e2);
  const float det = d11 * d22 - d12 * d12;
  if (!(det > 0)) return V2f(1.0f / 3, 1.0f / 3);
  const float u = std::clamp((d22 * d1 - d12 * d2) / det, 0.0f, 1.0f);
  const float v = std::clamp((d11 * d2 - d12 * d1) / det, 0.0f, 1.0f - u);
  return V2f(u, v);
}

}  // namespace

namespace {

// Spheres, disks and cylinders by boxes around them (a disk's and a tube's sphere of radius r
// about each end covers it): the radius only sets the power estimate of lights at infinity.
// An instanced shape by its mesh vertices, or the corners of its box, taken to world.
void extend_bounds(Imath::Box3f& box, const Shape& shape, const Scene& scene) {
  if (const auto* placed = std::get_if<InstancedShape>(&shape.geometry)) {
    const Instance& instance = scene.instances[placed->instance];
    const Shape& member = scene.shape_groups[instance.group].shapes[placed->member];
    if (const auto* mesh = std::get_if<TriangleMesh>(&member.geometry)) {
      for (const V3f& p : mesh->positions) box.extendBy(transform_point(instance.to_world, p));
      return;
    }
    Imath::Box3f local;
    extend_bounds(local, member, scene);
    box.extendBy(Imath::transform(local, instance.to_world));
  } else if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
    for (const V3f& p : mesh->positions) box.extendBy(p);
  } else if (const auto* s = std::get_if<Sphere>(&shape.geometry)) {
    box.extendBy(s->center - V3f(s->radius));
    box.extendBy(s->center + V3f(s->radius));
  } else if (const auto* disk = std::get_if<Disk>(&shape.geometry)) {
    V3f lo, hi;
    disk_bounds(*disk, lo, hi);
    box.extendBy(lo);
    box.extendBy(hi);
  } else if (const auto* c = std::get_if<Cylinder>(&shape.geometry)) {
    V3f lo, hi;
    cylinder_bounds(*c, lo, hi);
    box.extendBy(lo);
    box.extendBy(hi);
  } else if (const auto* sdf = std::get_if<SdfGrid>(&shape.geometry)) {
    V3f lo, hi;
    sdf_grid_bounds(*sdf, lo, hi);
    box.extendBy(lo);
    box.extendBy(hi);
  }
}

// A light sample whose direction ls.wi is set, completed with the point, its density and what
// the shape sends along -wi.
LightSample with_emission(LightSample ls, const Shape& shape, int shape_index, const V3f& p,
                          const V3f& ng, const V2f& uv, float dist, float pdf_sa) {
  ls.distance = dist;
  ls.point = p;
  ls.normal = ng;
  // One-sided emitters: light leaves the front side only.
  ls.radiance = dot(ng, ls.wi) < 0 ? emitted_radiance(shape, uv) : Color(0);
  ls.pdf = pdf_sa;
  ls.shape = shape_index;
  return ls;
}

}  // namespace

void scene_bounding_sphere(const Scene& scene, V3f& center, float& radius) {
  Imath::Box3f box;
  for (const Shape& shape : scene.shapes) extend_bounds(box, shape, scene);
  if (box.isEmpty()) {
    center = V3f(0);
    radius = 0;
    return;
  }
  center = box.center();
  radius = (box.max - box.min).length() / 2;
}

bool LightSet::at_infinity(Kind kind) {
  return kind == Kind::Directional || kind == Kind::Background || kind == Kind::Envmap;
}

LightSet::LightSet(const Scene& scene, LightSelection selection)
    : scene_(scene), shape_light_(scene.shapes.size(), -1) {
  std::vector<float> power;
  for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
    const Shape& shape = scene.shapes[i];
    if (!shape.emissive()) continue;
    Light light;
    light.index = int(i);
    light.area = shape_area(shape);
    if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
      double sum = 0;
      for (std::uint32_t t = 0; t < mesh->triangle_count(); ++t) {
        sum += triangle_area(*mesh, t);
        light.triangle_cdf.push_back(float(sum));
      }
      for (float& c : light.triangle_cdf) c = sum > 0 ? float(c / sum) : 1;
      // mesh_surface's normal, once per triangle rather than once per light sample.
      for (std::uint32_t t = 0; t < mesh->triangle_count(); ++t) {
        light.triangle_normals.push_back(mesh_surface(*mesh, t, 0, 0, shape.flip_normals).ng);
        const std::uint32_t* idx = &mesh->indices[3 * std::size_t(t)];
        light.triangle_longest_edge2.push_back(longest_edge2(
            mesh->positions[idx[0]], mesh->positions[idx[1]], mesh->positions[idx[2]]));
      }
    }
    if (light.area <= 0) continue;
    shape_light_[i] = int(lights_.size());
    lights_.push_back(std::move(light));
    power.push_back(luminance(shape.emission) * lights_.back().area * kPi);
  }
  for (std::size_t i = 0; i < scene.point_lights.size(); ++i) {
    lights_.push_back(Light{Kind::Point, int(i), {}, 0, {}, {}});
    power.push_back(luminance(scene.point_lights[i].intensity) * 4 * kPi);
  }
  for (std::size_t i = 0; i < scene.spot_lights.size(); ++i) {
    const SpotLight& spot = scene.spot_lights[i];
    lights_.push_back(Light{Kind::Spot, int(i), {}, 0, {}, {}});
    power.push_back(luminance(spot.intensity) * spot_falloff_solid_angle(spot) *
                    (spot.texture ? luminance(texture_mean(*spot.texture)) : 1.0f));
  }
  for (std::size_t i = 0; i < scene.projectors.size(); ++i) {
    lights_.push_back(Light{Kind::Projector, int(i), {}, 0, {}, {}});
    power.push_back(projector_power(scene.projectors[i]));
  }
  // Lights at infinity: the power that crosses the scene's bounding disk.
  V3f center;
  float radius = 0;
  scene_bounding_sphere(scene, center, radius);
  const float disk = kPi * radius * radius;
  for (std::size_t i = 0; i < scene.directional_lights.size(); ++i) {
    lights_.push_back(Light{Kind::Directional, int(i), {}, 0, {}, {}});
    power.push_back(disk * luminance(scene.directional_lights[i].irradiance));
  }
  // The constant background only where BSDF samples cannot find it (lights.h).
  const bool bsdf_finds_background = scene.integrator.type != IntegratorSettings::Type::Direct ||
                                     scene.integrator.bsdf_samples > 0;
  if (!is_black(scene.background) && !bsdf_finds_background) {
    background_light_ = int(lights_.size());
    lights_.push_back(Light{Kind::Background, -1, {}, 0, {}, {}});
    power.push_back(disk * 4 * kPi * luminance(scene.background));
  }
  if (scene.envmap && scene.envmap->distribution.integral() > 0 && scene.envmap->scale > 0) {
    envmap_light_ = int(lights_.size());
    lights_.push_back(Light{Kind::Envmap, -1, {}, 0, {}, {}});
    power.push_back(disk * float(envmap_luminance_integral(*scene.envmap)));
  }
  // Two groups, finite lights and lights at infinity, half the light samples each when both
  // exist (as Cycles 3.4 halves its samples between emitting triangles and lamps): the power
  // estimate of a light at infinity assumes the whole bounding disk is lit, which in a closed or
  // half-open room is mostly wasted on walls (torrey's box with its background as a light: by
  // power across all lights its lamp would get 26% of the light samples). Counting the finite
  // lights as one beside each light at infinity (pbrt-v4's BVH light sampler) gave the bathroom's
  // window panel a third against its sun and sky, whose samples mostly end on the walls: error of
  // one render at 16 / 64 spp, 128^2, -6% / -4% at the panel's radiance 30, -13% / -12% at 3000
  // (tools/bench_error_per_sample.sh, docs/performance.md). Within each
  // group, half in proportion to power, half uniform: power alone starves small bright lights
  // (in Veach's MIS scene the big sphere has 99% of the power and the glossy highlights of the
  // four small ones turned to fireflies). All-black groups fall back to uniform.
  std::size_t infinite = 0;
  for (const Light& light : lights_) infinite += at_infinity(light.kind) ? 1 : 0;
  const std::size_t finite = lights_.size() - infinite;
  const float infinite_share = finite == 0 ? 1.0f : infinite == 0 ? 0.0f : 0.5f;
  double total[2] = {0, 0};  // [finite, at infinity]
  for (std::size_t i = 0; i < power.size(); ++i) {
    float& p = power[i];
    p = std::isfinite(p) ? std::max(p, 0.0f) : 0.0f;
    total[at_infinity(lights_[i].kind)] += p;
  }
  double sum = 0;
  for (std::size_t i = 0; i < power.size(); ++i) {
    const bool far = at_infinity(lights_[i].kind);
    const float uniform = 1.0f / float(far ? infinite : finite);
    const double group_total = total[far];
    float pm = group_total > 0 ? 0.5f * float(power[i] / group_total) + 0.5f * uniform : uniform;
    pm *= far ? infinite_share : 1 - infinite_share;
    if (selection == LightSelection::Uniform) pm = 1.0f / float(power.size());
    pmf_.push_back(pm);
    sum += pm;
    cdf_.push_back(float(sum));
  }
  if (!cdf_.empty()) cdf_.back() = 1;
}

LightSample LightSet::sample(const V3f& ref, float u_select, const V2f& u) const {
  LightSample ls;
  if (lights_.empty()) return ls;
  std::size_t index = sample_cdf(cdf_, u_select);
  const Light& light = lights_[index];
  float choice = pmf_[index];
  if (choice <= 0) return ls;
  switch (light.kind) {
    case Kind::Shape:
      ls = sample_shape(light, ref, u);
      break;
    case Kind::Point:
    case Kind::Spot: {
      bool spot = light.kind == Kind::Spot;
      V3f position = spot ? scene_.spot_lights[light.index].position
                          : scene_.point_lights[light.index].position;
      V3f d = position - ref;
      float dist2 = dot(d, d);
      if (dist2 <= 0) return ls;
      ls.distance = std::sqrt(dist2);
      ls.wi = d / ls.distance;
      ls.point = position;
      ls.delta = true;
      ls.pdf = 1;
      if (!spot) {
        ls.radiance = scene_.point_lights[light.index].intensity / dist2;
        break;
      }
      const SpotLight& s = scene_.spot_lights[light.index];
      V3f local = normalize(transform_vector(s.to_local, -ls.wi));
      float falloff = spot_falloff(s, local);
      if (falloff <= 0) return LightSample{};
      Color intensity = s.intensity;
      if (s.texture) {
        float t = std::tan(s.cutoff_angle) * local.z;
        intensity *= eval_texture(*s.texture, V2f(0.5f + 0.5f * local.x / t, 0.5f + 0.5f * local.y / t));
      }
      ls.radiance = intensity * (falloff / dist2);
      break;
    }
    case Kind::Projector: {
      const ProjectorSample s = sample_projector(scene_.projectors[light.index], ref);
      if (is_black(s.radiance)) return ls;
      ls.wi = s.wi;
      ls.distance = s.distance;
      ls.point = s.position;
      ls.radiance = s.radiance;
      ls.delta = true;
      ls.pdf = 1;
      break;
    }
    case Kind::Directional: {
      const DirectionalLight& dl = scene_.directional_lights[light.index];
      ls.wi = -dl.direction;
      ls.radiance = dl.irradiance;
      ls.delta = ls.infinite = true;
      ls.pdf = 1;
      break;
    }
    case Kind::Background:
      ls.wi = sample_uniform_sphere(u);
      ls.radiance = scene_.background;
      ls.infinite = true;
      ls.pdf = kUniformSpherePdf;
      break;
    case Kind::Envmap: {
      EnvmapSample s = sample_envmap(*scene_.envmap, u);
      ls.wi = s.direction;
      ls.radiance = s.radiance;
      ls.infinite = true;
      ls.pdf = s.pdf;
      break;
    }
  }
  ls.pdf *= choice;
  return ls;
}

LightSample LightSet::sample_shape(const Light& light, const V3f& ref, const V2f& u) const {
  LightSample ls;
  const Shape& shape = scene_.shapes[light.index];
  V3f p, ng;
  V2f uv(0, 0);       // for a textured emission
  float pdf_sa = -1;  // the solid-angle density, when not from the area density 1 / area
  if (const auto* sphere = std::get_if<Sphere>(&shape.geometry)) {
    V3f to_center = sphere->center - ref;
    float dc2 = dot(to_center, to_center);
    float r2 = sphere->radius * sphere->radius;
    SurfacePoint sp;
    if (dc2 > r2 * 1.0001f && !shape.flip_normals) {
      // Outside: uniform in the cone the sphere subtends (pbrt-v3 section 14.2.2), which only
      // produces visible points, far less variance than area sampling for small lights.
      float dc = std::sqrt(dc2);
      float cos_max = std::sqrt(std::max(0.0f, 1 - r2 / dc2));
      if (1 - cos_max <= 0) return ls;
      Frame frame(to_center / dc);
      V3f dir = normalize(frame.to_world(sample_uniform_cone(u, cos_max)));
      // Nearest intersection with the sphere in double precision; the tangent case clamps.
      double b = dot(dir, to_center);
      double disc = std::max(0.0, b * b - (double(dc2) - double(r2)));
      double t = b - std::sqrt(disc);
      sp = sphere_surface(*sphere, ref + dir * float(t), false);
      pdf_sa = 1 / (2 * kPi * (1 - cos_max));
    } else {
      sp = sphere_surface(*sphere, sphere->center + sample_uniform_sphere(u) * sphere->radius,
                          shape.flip_normals);
    }
    p = sp.p;
    ng = sp.ng;
    uv = sp.uv;
  } else if (const auto* disk = std::get_if<Disk>(&shape.geometry)) {
    SurfacePoint sp = sample_disk(*disk, u, shape.flip_normals);
    p = sp.p;
    ng = sp.ng;
    uv = sp.uv;
  } else if (const auto* cylinder = std::get_if<Cylinder>(&shape.geometry)) {
    SurfacePoint sp = sample_cylinder(*cylinder, u, shape.flip_normals);
    p = sp.p;
    ng = sp.ng;
    uv = sp.uv;
  } else {
    return sample_mesh_triangle(light, std::get<TriangleMesh>(shape.geometry), ref, u);
  }
  V3f d = p - ref;
  float dist2 = dot(d, d);
  if (!(dist2 > 0)) return ls;
  float dist = std::sqrt(dist2);
  ls.wi = d / dist;
  if (pdf_sa < 0) {
    // Area density 1/A in solid angle: d^2 / (A |cos theta_light|) (Veach thesis eq. 8.10).
    float cos_l = std::fabs(dot(ng, ls.wi));
    if (!(cos_l > 0)) return LightSample{};
    pdf_sa = dist2 / (light.area * cos_l);
  }
  if (!(pdf_sa > 0) || !std::isfinite(pdf_sa)) return LightSample{};
  return with_emission(ls, shape, light.index, p, ng, uv, dist, pdf_sa);
}

LightSample LightSet::sample_mesh_triangle(const Light& light, const TriangleMesh& mesh,
                                           const V3f& ref, const V2f& u) const {
  LightSample ls;
  const Shape& shape = scene_.shapes[light.index];
  // Reuse u.x: pick the triangle, then rescale the remainder into [0, 1) for the point.
  std::size_t t = sample_cdf(light.triangle_cdf, u.x);
  float lo = t == 0 ? 0 : light.triangle_cdf[t - 1], hi = light.triangle_cdf[t];
  float ux = hi > lo ? std::clamp((u.x - lo) / (hi - lo), 0.0f, 0.99999994f) : 0.5f;
  const V3f ng = light.triangle_normals[t];
  const std::uint32_t* idx = &mesh.indices[3 * t];
  const V3f &p0 = mesh.positions[idx[0]], &p1 = mesh.positions[idx[1]],
            &p2 = mesh.positions[idx[2]];
  const float plane_distance = dot(ng, p0 - ref);
  // One-sided: from behind the triangle's plane (or in it) no point of it sends light to ref
  // (ng . (p - ref) is this distance for every p on it): no sample to place. In torrey's box
  // the ceiling, 0.5 above the lamp, is behind it and in its solid-angle range.
  if (!(plane_distance < 0)) return ls;
  const auto solid = prefer_solid_angle(light.triangle_longest_edge2[t], plane_distance)
                         ? spherical_triangle(p0, p1, p2, ref)
                         : std::nullopt;
  V3f p;
  float dist = 0, pdf_sa = 0;
  V2f b(0, 0);
  if (solid) {
    // The direction first, then where it meets the triangle's plane: direction and distance
    // are the sample's own, with nothing to renormalise.
    ls.wi = sample_spherical_triangle(*solid, V2f(ux, u.y));
    const float along = dot(ng, ls.wi);
    dist = along != 0 ? plane_distance / along : 0;
    if (!(dist > 0) || !std::isfinite(dist)) return LightSample{};
    p = ref + ls.wi * dist;
    pdf_sa = (hi - lo) / solid->solid_angle;
    if (shape.emission_texture) b = triangle_barycentrics(p0, p1, p2, p);
  } else {
    b = sample_uniform_triangle(V2f(ux, u.y));
    // The point only: emission needs none of mesh_surface's shading data.
    p = mesh_point(mesh, std::uint32_t(t), b.x, b.y);
    const V3f d = p - ref;
    const float dist2 = dot(d, d);
    if (!(dist2 > 0)) return LightSample{};
    dist = std::sqrt(dist2);
    ls.wi = d / dist;
    // Area density 1/A in solid angle: d^2 / (A |cos theta_light|) (Veach thesis eq. 8.10).
    const float cos_l = std::fabs(dot(ng, ls.wi));
    if (!(cos_l > 0)) return LightSample{};
    pdf_sa = dist2 / (light.area * cos_l);
  }
  if (!(pdf_sa > 0) || !std::isfinite(pdf_sa)) return LightSample{};
  const V2f uv = shape.emission_texture
                     ? mesh_surface(mesh, std::uint32_t(t), b.x, b.y, false).uv
                     : V2f(0, 0);
  return with_emission(ls, shape, light.index, p, ng, uv, dist, pdf_sa);
}

float LightSet::pdf(int shape_index, std::uint32_t primitive, const V3f& ref,
                    const SurfacePoint& on_light) const {
  int index = shape_light_[shape_index];
  if (index < 0) return 0;
  const Light& light = lights_[index];
  const Shape& shape = scene_.shapes[shape_index];
  if (const auto* sphere = std::get_if<Sphere>(&shape.geometry)) {
    V3f to_center = sphere->center - ref;
    float dc2 = dot(to_center, to_center);
    float r2 = sphere->radius * sphere->radius;
    if (dc2 > r2 * 1.0001f && !shape.flip_normals) {
      float cos_max = std::sqrt(std::max(0.0f, 1 - r2 / dc2));
      if (1 - cos_max <= 0) return 0;
      return pmf_[index] / (2 * kPi * (1 - cos_max));
    }
  }
  if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
    const std::uint32_t* idx = &mesh->indices[3 * std::size_t(primitive)];
    const V3f &p0 = mesh->positions[idx[0]], &p1 = mesh->positions[idx[1]],
              &p2 = mesh->positions[idx[2]];
    const float plane_distance = dot(light.triangle_normals[primitive], p0 - ref);
    if (prefer_solid_angle(light.triangle_longest_edge2[primitive], plane_distance)) {
      if (const auto solid = spherical_triangle(p0, p1, p2, ref)) {
        const float lo = primitive == 0 ? 0 : light.triangle_cdf[primitive - 1];
        return pmf_[index] * (light.triangle_cdf[primitive] - lo) / solid->solid_angle;
      }
    }
  }
  return pmf_[index] * area_to_solid_angle(1 / light.area, ref, on_light.p, on_light.ng);
}

std::array<EscapedLight, 2> LightSet::escaped(const V3f& d) const {
  std::array<EscapedLight, 2> out;
  out[0].radiance = scene_.background;
  if (background_light_ >= 0) out[0].pdf = pmf_[background_light_] * kUniformSpherePdf;
  if (scene_.envmap) {
    out[1].radiance = envmap_radiance(*scene_.envmap, d);
    if (envmap_light_ >= 0) out[1].pdf = pmf_[envmap_light_] * envmap_pdf(*scene_.envmap, d);
  }
  return out;
}

}  // namespace darkroom
