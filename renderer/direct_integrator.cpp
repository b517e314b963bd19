// Mitsuba's `direct` integrator: emitters seen by the camera ray, plus light reflected once from
// the first surface, estimated with `emitter_samples` light samples and `bsdf_samples` BSDF
// samples combined by the power heuristic over the sample counts (Veach 1997, eq. 9.13 with
// n_l, n_b samples per technique). No indirect light; unbiased for the one-bounce integral.
#include <cmath>

#include "renderer/bsdf/shading_frame.h"
#include "renderer/integrator.h"
#include "renderer/sampling.h"

namespace darkroom {

namespace {

// Power-heuristic weight of a technique taking n_a samples of density pdf_a against one taking
// n_b of density pdf_b; 0 when both vanish.
float mis_weight(float n_a, float pdf_a, float n_b, float pdf_b) {
  const float a = n_a * pdf_a, b = n_b * pdf_b;
  if (!(a > 0)) return 0;
  return a * a / (a * a + b * b);
}

}  // namespace

PathResult trace_direct(const PathContext& ctx, V3f o, V3f d, Sampler& rng,
                        const PacketHit* camera_hit) {
  const Scene& scene = ctx.scene;
  const IntegratorSettings& settings = scene.integrator;
  const bool show_emitters = !settings.hide_emitters;
  PathResult result;
  RayHit hit;
  ++result.rays;
  const float t_max = camera_ray_length(scene.camera, d);  // to the far clip plane
  if (ctx.ray_log) ctx.ray_log->push_back({o, d, t_max, false});
  const bool found = camera_hit ? (hit = camera_hit->hit, camera_hit->found)
                                : ctx.embree.intersect(o, d, t_max, hit);
  if (!found) {
    if (show_emitters)
      for (const EscapedLight& e : ctx.lights.escaped(d)) result.radiance += e.radiance;
    return result;
  }
  const Shape& shape = scene.shapes[hit.shape];
  const SurfacePoint sp = ctx.embree.surface(hit, o, d);
  const V3f wo_world = -d;
  if (show_emitters && shape.emissive() && dot(sp.ng, wo_world) > 0)
    result.radiance += emitted_radiance(shape, sp);
  if (shape.bsdf < 0) return result;
  const Bsdf& bsdf = scene.bsdfs[shape.bsdf];
  result.albedo = bsdf_albedo(bsdf, sp.texture_coords());
  result.normal = sp.ns;

  const ShadingFrame frame = shading_frame(bsdf, sp, wo_world);
  const V3f wo = frame.to_local(wo_world);
  const float n_light = float(settings.emitter_samples), n_bsdf = float(settings.bsdf_samples);
  // A delta BSDF reflects no light-sampled direction: all its light comes from BSDF samples.
  const bool light_sampling = !ctx.lights.empty() && !bsdf_is_delta(bsdf) && n_light > 0;

  if (light_sampling) {
    for (int i = 0; i < settings.emitter_samples; ++i) {
      const Sampler::ChoiceAndPoint u = rng.next_choice_and_point();
      const LightSample ls = ctx.lights.sample(sp.p, u.choice, u.point);
      if (!(ls.pdf > 0) || is_black(ls.radiance)) continue;
      const V3f wi = frame.to_local(ls.wi);
      const Color f =
          bsdf_eval(bsdf, wo, wi, sp.texture_coords()) * (std::fabs(wi.z) * frame.weight(ls.wi));
      if (is_black(f)) continue;
      const V3f origin = offset_ray_origin(sp.p, dot(ls.wi, sp.ng) > 0 ? sp.ng : -sp.ng);
      // Lights at infinity: the shadow ray is unbounded.
      const V3f to_light = ls.infinite ? ls.wi : ls.point - origin;
      const float dist = ls.infinite ? kInfinity : to_light.length();
      const V3f dir = ls.infinite ? ls.wi : to_light / dist;
      ++result.rays;
      if (ctx.ray_log && dist > 0) ctx.ray_log->push_back({origin, dir, dist * (1 - 1e-4f), true});
      if (!(dist > 0) || !light_visible(ctx, origin, dir, dist, ls.shape, result.rays)) continue;
      // A delta light has no BSDF-sampling counterpart: its samples carry full weight.
      const float weight =
          ls.delta || n_bsdf == 0
              ? 1
              : mis_weight(n_light, ls.pdf, n_bsdf, bsdf_pdf(bsdf, wo, wi, sp.texture_coords()));
      result.radiance += f * ls.radiance * (weight / (ls.pdf * n_light));
    }
  }

  for (int i = 0; i < settings.bsdf_samples; ++i) {
    const Sampler::ChoiceAndPoint u = rng.next_choice_and_point();
    const auto s = bsdf_sample(bsdf, wo, sp.texture_coords(), u.point, u.choice);
    if (!s || is_black(s->weight)) continue;
    const V3f dir = normalize(frame.to_world(s->wi));
    const Color sample_weight = s->weight * frame.weight(dir);
    const V3f origin = offset_ray_origin(sp.p, dot(dir, sp.ng) > 0 ? sp.ng : -sp.ng);
    RayHit next;
    ++result.rays;
    if (ctx.ray_log) ctx.ray_log->push_back({origin, dir, kInfinity, false});
    if (!ctx.embree.intersect(origin, dir, kInfinity, next)) {
      // The background and the env map are light-sampled too: each weighted against its pdf.
      for (const EscapedLight& e : ctx.lights.escaped(dir)) {
        if (is_black(e.radiance)) continue;
        const float weight =
            s->delta || !light_sampling ? 1 : mis_weight(n_bsdf, s->pdf, n_light, e.pdf);
        result.radiance += sample_weight * e.radiance * (weight / n_bsdf);
      }
      continue;
    }
    const Shape& light = scene.shapes[next.shape];
    if (!light.emissive()) continue;
    const SurfacePoint lp = ctx.embree.surface(next, origin, dir);
    if (!(dot(lp.ng, -dir) > 0)) continue;
    const float weight = s->delta || !light_sampling
                             ? 1
                             : mis_weight(n_bsdf, s->pdf, n_light,
                                          ctx.lights.pdf(next.shape, next.primitive, origin, lp));
    result.radiance += sample_weight * emitted_radiance(light, lp) * (weight / n_bsdf);
  }
  return result;
}

}  // namespace darkroom
