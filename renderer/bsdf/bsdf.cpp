#include "renderer/bsdf/bsdf.h"

#include <algorithm>

namespace darkroom {

namespace {

template <typename M>
constexpr bool kTransmitsV = requires { M::kTransmits; };

// Mitsuba's sidedness for reflection-only models: seen from the back, a one-sided BSDF is
// black; a two-sided one mirrors the configuration to the front. Returns false when the pair
// must evaluate to zero.
bool to_front(const Bsdf& bsdf, V3f& wo, V3f& wi) {
  if (wo.z < 0) {
    if (!bsdf.two_sided) return false;
    wo.z = -wo.z;
    wi.z = -wi.z;
  }
  return wo.z > 0 && wi.z > 0;
}

V3f mirrored(const V3f& w) { return V3f(w.x, w.y, -w.z); }

float opacity_at(const Bsdf& bsdf, const TextureCoords& uv) {
  if (!bsdf.opacity) return 1;
  return std::clamp(luminance(eval_texture(*bsdf.opacity, uv)), 0.0f, 1.0f);
}

Color model_eval(const Bsdf& bsdf, const V3f& wo_in, const V3f& wi_in, const TextureCoords& uv) {
  return std::visit(
      [&](const auto& m) -> Color {
        if constexpr (kTransmitsV<std::decay_t<decltype(m)>>) {
          if (wo_in.z == 0 || wi_in.z == 0) return Color(0);
          if (bsdf.two_sided && wo_in.z < 0)  // a principled without transmission
            return eval(m, mirrored(wo_in), mirrored(wi_in), uv);
          return eval(m, wo_in, wi_in, uv);
        } else {
          V3f wo = wo_in, wi = wi_in;
          if (!to_front(bsdf, wo, wi)) return Color(0);
          return eval(m, wo, wi, uv);
        }
      },
      bsdf.model);
}

float model_pdf(const Bsdf& bsdf, const V3f& wo_in, const V3f& wi_in, const TextureCoords& uv) {
  return std::visit(
      [&](const auto& m) -> float {
        if constexpr (kTransmitsV<std::decay_t<decltype(m)>>) {
          if (wo_in.z == 0 || wi_in.z == 0) return 0;
          if (bsdf.two_sided && wo_in.z < 0) return pdf(m, mirrored(wo_in), mirrored(wi_in), uv);
          return pdf(m, wo_in, wi_in, uv);
        } else {
          V3f wo = wo_in, wi = wi_in;
          if (!to_front(bsdf, wo, wi)) return 0;
          return pdf(m, wo, wi, uv);
        }
      },
      bsdf.model);
}

std::optional<BsdfSample> model_sample(const Bsdf& bsdf, const V3f& wo_in, const TextureCoords& uv,
                                       const V2f& u, float u_lobe) {
  return std::visit(
      [&](const auto& m) -> std::optional<BsdfSample> {
        if (wo_in.z == 0) return std::nullopt;
        if constexpr (kTransmitsV<std::decay_t<decltype(m)>>) {
          const bool flipped = bsdf.two_sided && wo_in.z < 0;
          auto s = sample(m, flipped ? mirrored(wo_in) : wo_in, uv, u, u_lobe);
          if (!s || s->wi.z == 0 || s->pdf <= 0) return std::nullopt;
          if (flipped) s->wi = mirrored(s->wi);
          return s;
        } else {
          V3f wo = wo_in;
          const bool flipped = wo.z < 0;
          if (flipped) {
            if (!bsdf.two_sided) return std::nullopt;
            wo.z = -wo.z;
          }
          auto s = sample(m, wo, uv, u, u_lobe);
          if (!s || s->wi.z <= 0 || s->pdf <= 0) return std::nullopt;
          if (flipped) s->wi.z = -s->wi.z;
          return s;
        }
      },
      bsdf.model);
}

}  // namespace

Color bsdf_eval(const Bsdf& bsdf, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  if (!bsdf.opacity) return model_eval(bsdf, wo, wi, uv);
  const float opacity = opacity_at(bsdf, uv);
  return opacity > 0 ? model_eval(bsdf, wo, wi, uv) * opacity : Color(0);
}

float bsdf_pdf(const Bsdf& bsdf, const V3f& wo, const V3f& wi, const TextureCoords& uv) {
  if (!bsdf.opacity) return model_pdf(bsdf, wo, wi, uv);
  const float opacity = opacity_at(bsdf, uv);
  return opacity > 0 ? model_pdf(bsdf, wo, wi, uv) * opacity : 0;
}

std::optional<BsdfSample> bsdf_sample(const Bsdf& bsdf, const V3f& wo, const TextureCoords& uv,
                                      const V2f& u, float u_lobe) {
  if (!bsdf.opacity) return model_sample(bsdf, wo, uv, u, u_lobe);
  // mask: the null lobe with probability 1 - opacity (weight (1 - opacity) / (1 - opacity)),
  // else the model with u_lobe rescaled to [0, 1) (weight unchanged, pdf times opacity).
  const float opacity = opacity_at(bsdf, uv);
  if (u_lobe >= opacity) return BsdfSample{-wo, Color(1), 1 - opacity, true};
  auto s = model_sample(bsdf, wo, uv, u, std::min(u_lobe / opacity, 0.99999994f));
  if (s) s->pdf *= opacity;
  return s;
}

bool bsdf_is_delta(const Bsdf& bsdf) {
  if (const auto* blend = std::get_if<BlendBsdf>(&bsdf.model))
    return bsdf_is_delta(*blend->first) && bsdf_is_delta(*blend->second);
  return std::holds_alternative<MirrorBsdf>(bsdf.model) ||
         std::holds_alternative<DielectricBsdf>(bsdf.model) ||
         std::holds_alternative<ThinDielectricBsdf>(bsdf.model) ||
         std::holds_alternative<ConductorBsdf>(bsdf.model);
}

bool bsdf_transmits(const BsdfModel& model) {
  if (const auto* principled = std::get_if<PrincipledBsdf>(&model))
    return principled->spec_trans_given;
  if (const auto* blend = std::get_if<BlendBsdf>(&model))
    return bsdf_transmits(blend->first->model) || bsdf_transmits(blend->second->model);
  return std::visit([](const auto& m) { return kTransmitsV<std::decay_t<decltype(m)>>; }, model);
}

Color bsdf_albedo(const Bsdf& bsdf, const TextureCoords& uv) {
  if (const auto* blend = std::get_if<BlendBsdf>(&bsdf.model)) {
    const float w = std::clamp(luminance(eval_texture(blend->weight, uv)), 0.0f, 1.0f);
    return bsdf_albedo(*blend->first, uv) * (1 - w) + bsdf_albedo(*blend->second, uv) * w;
  }
  return std::visit(
      [&](const auto& m) -> Color {
        if constexpr (requires { m.diffuse; })
          return eval_texture(m.diffuse, uv);
        else if constexpr (requires { m.base_color; })
          return eval_texture(m.base_color, uv);
        else if constexpr (requires { m.reflectance; })
          return eval_texture(m.reflectance, uv);
        else if constexpr (requires { m.specular_reflectance; })
          return eval_texture(m.specular_reflectance, uv);
        else
          return Color(0);  // blendbsdf: handled above
      },
      bsdf.model);
}

}  // namespace darkroom
