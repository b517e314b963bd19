#include "renderer/integrator.h"

#include <cmath>

#include "renderer/bsdf/shading_frame.h"
#include "renderer/sampling.h"

namespace darkroom {

// Whether the light point at `dist` along o + t d is unoccluded. The shadow ray stops 1e-4
// short of it, far above a triangle hit's float error. A sphere's is not so small: its far root
// (a shadow ray inside an enclosing sphere light) has an error of ~eps r^2 / dist, so short chords
// would hit the light itself before t_max; measured on the emitting-sphere furnace, 1.6e-4 of the
// shadow rays were lost that way. For spheres an apparent occlusion is therefore checked with
// the closest hit: it is the light itself within 1% of the distance, or a real occluder.
bool light_visible(const PathContext& ctx, const V3f& o, const V3f& d, float dist,
                   int light_shape, std::uint64_t& rays) {
  if (!ctx.embree.occluded(o, d, dist * (1 - 1e-4f))) return true;
  if (light_shape < 0 || !std::holds_alternative<Sphere>(ctx.scene.shapes[light_shape].geometry))
    return false;
  ++rays;
  RayHit hit;
  return ctx.embree.intersect(o, d, dist * (1 + 1e-3f), hit) && hit.shape == light_shape &&
         hit.t > dist * 0.99f;
}

namespace {

// MIS weight of an emitter found by a BSDF-sampled ray, light_pdf being the density with which
// light sampling produces the same point: 1 after a delta bounce (light sampling cannot).
float bsdf_hit_weight(const PathSettings& settings, bool previous_delta, float previous_pdf,
                      float light_pdf) {
  if (previous_delta) return 1;
  if (settings.strategy == LightStrategy::LightOnly) return light_pdf > 0 ? 0 : 1;
  if (settings.strategy == LightStrategy::Mis) return power_heuristic(previous_pdf, light_pdf);
  return 1;
}

}  // namespace

PathResult trace_path(const PathContext& ctx, V3f o, V3f d, Sampler& rng,
                      const PacketHit* camera_hit) {
  const Scene& scene = ctx.scene;
  if (scene.integrator.type == IntegratorSettings::Type::Direct)
    return trace_direct(ctx, o, d, rng, camera_hit);
  const bool hide_emitters = scene.integrator.hide_emitters;  // from camera rays only
  const PathSettings& settings = ctx.settings;
  const int max_depth = settings.max_depth;
  const bool use_light_sampling =
      settings.strategy != LightStrategy::BsdfOnly && !ctx.lights.empty();
  PathResult result;
  Color throughput(1);
  bool previous_delta = true;  // the camera ray counts as delta: no MIS weight on direct hits
  float previous_pdf = 0;
  V3f previous_point = o;

  // depth = number of segments of the path up to the vertex this ray finds.
  for (int depth = 1;; ++depth) {
    RayHit hit;
    ++result.rays;
    // The camera ray ends at the far clip plane.
    const float t_max = depth == 1 ? camera_ray_length(scene.camera, d) : kInfinity;
    if (ctx.ray_log) ctx.ray_log->push_back({o, d, t_max, false});
    const bool found = depth == 1 && camera_hit ? (hit = camera_hit->hit, camera_hit->found)
                                                : ctx.embree.intersect(o, d, t_max, hit);
    if (!found) {
      // The background and the env map, light-sampled too: each weighted against its light pdf.
      if ((max_depth < 0 || depth <= max_depth) && !(hide_emitters && depth == 1))
        for (const EscapedLight& e : ctx.lights.escaped(d))
          if (!is_black(e.radiance))
            result.radiance +=
                throughput * e.radiance * bsdf_hit_weight(settings, previous_delta, previous_pdf, e.pdf);
      break;
    }
    const Shape& shape = scene.shapes[hit.shape];
    // The path's last vertex adds only emission: on anything else it ends here, before the
    // surface's normals and uv (in direct light half the surfaces a path computes).
    if (depth > 1 && max_depth >= 0 && depth >= max_depth && !shape.emissive()) break;
    SurfacePoint sp = ctx.embree.surface(hit, o, d);
    V3f wo_world = -d;

    if (shape.emissive() && dot(sp.ng, wo_world) > 0 && (max_depth < 0 || depth <= max_depth) &&
        !(hide_emitters && depth == 1)) {
      float light_pdf = previous_delta ? 0 : ctx.lights.pdf(hit.shape, hit.primitive, previous_point, sp);
      result.radiance +=
          throughput * emitted_radiance(shape, sp) *
          bsdf_hit_weight(settings, previous_delta, previous_pdf, light_pdf);
    }
    if (shape.bsdf < 0) break;
    const Bsdf& bsdf = scene.bsdfs[shape.bsdf];
    if (depth == 1) {
      result.albedo = bsdf_albedo(bsdf, sp.texture_coords());
      result.normal = sp.ns;
    }
    if (max_depth >= 0 && depth >= max_depth) break;

    const ShadingFrame frame = shading_frame(bsdf, sp, wo_world);
    V3f wo = frame.to_local(wo_world);

    // Next-event estimation: a path one segment longer, allowed since depth + 1 <= max_depth.
    if (use_light_sampling && !bsdf_is_delta(bsdf)) {
      const Sampler::ChoiceAndPoint u = rng.next_choice_and_point();
      LightSample ls = ctx.lights.sample(sp.p, u.choice, u.point);
      if (ls.pdf > 0 && !is_black(ls.radiance)) {
        V3f wi = frame.to_local(ls.wi);
        Color f =
            bsdf_eval(bsdf, wo, wi, sp.texture_coords()) * (std::fabs(wi.z) * frame.weight(ls.wi));
        if (!is_black(f)) {
          V3f origin = offset_ray_origin(sp.p, dot(ls.wi, sp.ng) > 0 ? sp.ng : -sp.ng);
          // Lights at infinity: the shadow ray is unbounded.
          V3f to_light = ls.infinite ? ls.wi : ls.point - origin;
          float dist = ls.infinite ? kInfinity : to_light.length();
          V3f dir = ls.infinite ? ls.wi : to_light / dist;
          ++result.rays;
          if (ctx.ray_log && dist > 0) ctx.ray_log->push_back({origin, dir, dist * (1 - 1e-4f), true});
          if (dist > 0 && light_visible(ctx, origin, dir, dist, ls.shape, result.rays)) {
            float weight = 1;
            if (!ls.delta && settings.strategy == LightStrategy::Mis)
              weight = power_heuristic(ls.pdf, bsdf_pdf(bsdf, wo, wi, sp.texture_coords()));
            result.radiance += throughput * f * ls.radiance * (weight / ls.pdf);
          }
        }
      }
    }

    // BSDF sampling: the next segment.
    const Sampler::ChoiceAndPoint u = rng.next_choice_and_point();
    auto s = bsdf_sample(bsdf, wo, sp.texture_coords(), u.point, u.choice);
    if (!s) break;
    d = normalize(frame.to_world(s->wi));
    throughput *= s->weight * frame.weight(d);
    if (is_black(throughput)) break;
    previous_delta = s->delta;
    previous_pdf = s->pdf;
    o = offset_ray_origin(sp.p, dot(d, sp.ng) > 0 ? sp.ng : -sp.ng);
    // The light pdf of whatever this ray hits is taken from where the ray really starts: from
    // sp.p the hit of a grazing ray lies in a slightly different direction than d, which on
    // an enclosing sphere light biased the MIS sum by -1.3e-5.
    previous_point = o;

    // Russian roulette (Arvo and Kirk 1990): continue with probability q, divide by q; unbiased.
    if (depth >= settings.roulette_depth) {
      float q = std::min(max_component(throughput), 0.95f);
      if (rng.next_float() >= q) break;
      throughput /= q;
    }
  }
  return result;
}

}  // namespace darkroom
