// Mitsuba 3's `blendbsdf` (bsdf.h): the parts evaluated through the dispatchers, so that each
// keeps its own sidedness, mask and delta lobes.
#include <algorithm>
#include <cmath>

#include "renderer/bsdf/bsdf.h"

namespace darkroom {

namespace {

float blend_weight(const BlendBsdf& b, const TextureCoords& uv) {
  return std::clamp(luminance(eval_texture(b.weight, uv)), 0.0f, 1.0f);
}

}  // namespace

Color eval(const BlendBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const float w = blend_weight(b, uv);
  return bsdf_eval(*b.first, wo, wi, uv) * (1 - w) + bsdf_eval(*b.second, wo, wi, uv) * w;
}

float pdf(const BlendBsdf& b, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  const float w = blend_weight(b, uv);
  return bsdf_pdf(*b.first, wo, wi, uv) * (1 - w) + bsdf_pdf(*b.second, wo, wi, uv) * w;
}

std::optional<BsdfSample> sample(const BlendBsdf& b, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe) {
  const float w = blend_weight(b, uv);
  // Mitsuba's order: the second part below w, the first above; u_lobe rescaled for the part.
  const bool second = u_lobe < w;
  const float part_probability = second ? w : 1 - w;
  if (!(part_probability > 0)) return std::nullopt;
  const float u_part = std::min((second ? u_lobe : u_lobe - w) / part_probability, 0.99999994f);
  auto s = bsdf_sample(second ? *b.second : *b.first, wo, uv, u, u_part);
  if (!s) return std::nullopt;
  if (s->delta) {
    s->pdf *= part_probability;
    return s;
  }
  s->pdf = pdf(b, wo, s->wi, uv);
  if (!(s->pdf > 0)) return std::nullopt;
  s->weight = eval(b, wo, s->wi, uv) * (std::fabs(s->wi.z) / s->pdf);
  return s;
}

}  // namespace darkroom
