// BSDFs: plain parameter structs in a variant (lajolla style), one model per file in bsdf/.
//
// Every model works in the local shading frame (z = shading normal). wo points back along the
// path (towards the camera), wi is the sampled direction (towards the light): Mitsuba's si.wi is
// our wo. Reflection-only models see the front side only: the dispatchers below take care of
// sides (Mitsuba's convention: a BSDF is black seen from the back unless wrapped in `twosided`)
// and of reflection-only (wi on wo's side). Models with kTransmits (the dielectrics, the
// principled ones) get wo and wi on either side, as Mitsuba's dielectrics, and see sides
// themselves.
//   eval   -> f(wo, wi), the BSDF value *without* the cosine. Reflection: eval(wo, wi) ==
//             eval(wi, wo). Transmission carries Mitsuba's radiance scaling (1/eta^2 on entering
//             a denser medium), so there eval(wo, wi) / n(wo)^2 == eval(wi, wo) / n(wi)^2, n the
//             IOR on each direction's side (Veach 1997, eq. 5.14);
//   pdf    -> solid-angle density of sample() producing wi (its non-delta part);
//   sample -> wi with weight = f |cos| / pdf (or the delta lobe's weight), pdf and a delta flag.
#pragma once

#include <algorithm>
#include <memory>
#include <optional>
#include <variant>
#include <vector>

#include "renderer/bsdf/microfacet.h"
#include "renderer/math.h"
#include "renderer/texture.h"

namespace darkroom {

// Lambertian: f = rho / pi.
struct DiffuseBsdf {
  Texture reflectance{ConstantTexture{Color(0.5f)}};
};

// Perfect specular reflection with Schlick's Fresnel, F0 = reflectance (torrey's `mirror`).
struct MirrorBsdf {
  Texture reflectance{ConstantTexture{Color(1)}};
};

// A diffuse base under a smooth dielectric coat (Mitsuba's `plastic`, with Schlick's Fresnel
// in place of the exact one and no internal reflections): specular lobe F(wo) * specular, and a
// diffuse lobe rho/pi * (1 - F(wi)) (1 - F(wo)), which is reciprocal and conserves energy.
struct PlasticBsdf {
  Texture diffuse{ConstantTexture{Color(0.5f)}};
  Color specular{1};
  float eta = 1.49f / 1.000277f;  // intIOR / extIOR, Mitsuba's polypropylene default
};

// Modified Phong (Lafortune and Willems 1994): f = rho (n + 2) / (2 pi) cos^n(alpha), alpha the
// angle between wi and wo's mirror direction. Reciprocal; albedo rho at normal incidence.
struct PhongBsdf {
  Texture reflectance{ConstantTexture{Color(0.5f)}};
  float exponent = 30;
};
// cos(alpha) of the Phong lobes: wi against wo's mirror direction, clamped at 0.
inline float phong_cos_alpha(const V3f& wo, const V3f& wi) {
  return std::max(0.0f, dot(V3f(-wo.x, -wo.y, wo.z), wi));
}

// Mitsuba 0.5/0.6's `phong` (src/bsdfs/phong.cpp there): a diffuse lobe plus the modified Phong
// lobe, f = rho_d / pi + rho_s (n + 2) / (2 pi) cos^n(alpha); the specular lobe is sampled with
// probability specular_sampling_weight = lum(mean rho_s) / (lum(mean rho_d) + lum(mean rho_s)).
struct MitsubaPhongBsdf {
  Texture diffuse{ConstantTexture{Color(0.5f)}};
  Texture specular{ConstantTexture{Color(0.2f)}};
  float exponent = 30;
  float specular_sampling_weight = 0.2f / 0.7f;
};

// Normalised Blinn-Phong (torrey's `blinn_phong`): f = F(wo.h) (n + 2) / (4 pi (2 - 2^(-n/2)))
// (n.h)^n, normalised so that its integral without the cosine is 1 (F. Giesen 2009, "Phong
// normalization factor derivation").
struct BlinnPhongBsdf {
  Texture reflectance{ConstantTexture{Color(0.5f)}};
  float exponent = 30;
};

// Torrance-Sparrow microfacet BRDF with the normalised Blinn distribution D = (n + 2)/(2 pi)
// (n.h)^n, Smith shadowing through the Beckmann equivalent alpha = sqrt(2 / (n + 2)) and
// Walter et al. 2007 eq. 27's rational G1; Schlick Fresnel with F0 = reflectance (torrey's
// `blinn_microfacet`).
struct BlinnMicrofacetBsdf {
  Texture reflectance{ConstantTexture{Color(1)}};
  float exponent = 30;
};

// ---- Mitsuba 3's models (defaults: Mitsuba 3's plugin documentation) ----
inline const Texture kWhite{ConstantTexture{Color(1)}};
inline constexpr float kBk7OverAir = float(1.5046 / 1.000277);
inline constexpr float kPolypropyleneOverAir = float(1.49 / 1.000277);

// Smooth dielectric interface (`dielectric`): reflection with probability F (exact Fresnel),
// else refraction with weight 1/eta^2 across the interface. eta = int_ior / ext_ior.
struct DielectricBsdf {
  static constexpr bool kTransmits = true;
  float eta = kBk7OverAir;
  Texture specular_reflectance = kWhite, specular_transmittance = kWhite;
};

// A thin dielectric sheet (`thindielectric`): the two interfaces' reflections summed in closed
// form, R' = R + T R T + ... = 2R / (1 + R); the rest passes straight through (wi = -wo).
struct ThinDielectricBsdf {
  static constexpr bool kTransmits = true;
  float eta = kBk7OverAir;
  Texture specular_reflectance = kWhite, specular_transmittance = kWhite;
};

// Rough dielectric interface (`roughdielectric`; Walter et al. 2007, "Microfacet Models for
// Refraction through Rough Surfaces", eq. 20 and 21, with Mitsuba's radiance scaling).
struct RoughDielectricBsdf {
  static constexpr bool kTransmits = true;
  float eta = kBk7OverAir;
  Roughness roughness;
  Texture specular_reflectance = kWhite, specular_transmittance = kWhite;
};

// Smooth conductor (`conductor`): a mirror with exact Fresnel of the complex IOR eta + i k
// (RGB). eta = 0, k = 1 is Mitsuba's material "none", a 100% mirror.
struct ConductorBsdf {
  Color eta{0}, k{1};
  Texture specular_reflectance = kWhite;
};

// Rough conductor (`roughconductor`): Torrance-Sparrow with the microfacet distribution,
// separable Smith masking G1(wo) G1(wi) and the conductor's Fresnel (Walter et al. 2007, eq. 20).
struct RoughConductorBsdf {
  Color eta{0}, k{1};
  Roughness roughness;
  Texture specular_reflectance = kWhite;
};

// Mitsuba 3's smooth `plastic`: a delta coat lobe F(wo) specular_reflectance over a diffuse base
// seen through the coat, with the internal reflections of the base summed as a geometric series:
// rho / (1 - Fdr) (linear) or rho / (1 - rho Fdr) (`nonlinear`), times (1 - F(wo)) (1 - F(wi)) /
// eta^2 (Mitsuba 3 plastic.cpp; Fdr = the diffuse Fresnel reflectance seen from inside).
// Call prepare() after setting the parameters.
struct MitsubaPlasticBsdf {
  Texture diffuse{ConstantTexture{Color(0.5f)}};
  Texture specular = kWhite;
  float eta = kPolypropyleneOverAir;
  bool nonlinear = false;
  // Derived by prepare():
  float fdr_internal = 0;               // Fdr(1 / eta)
  float specular_sampling_weight = 0.5f;  // mean(specular) / (mean(diffuse) + mean(specular))
};

// Mitsuba 3's `roughplastic`: a rough dielectric coat (isotropic, constant alpha) over a diffuse
// base; the base is lit through the coat's rough transmittance T(cos), tabulated over 64 cosines,
// and its internal reflections use the coat's hemispherical internal reflectance (Mitsuba 3
// roughplastic.cpp). Call prepare() after setting the parameters.
struct RoughPlasticBsdf {
  Texture diffuse{ConstantTexture{Color(0.5f)}};
  Texture specular = kWhite;
  float eta = kPolypropyleneOverAir;
  bool nonlinear = false;
  Microfacet distribution;
  // Derived by prepare():
  std::shared_ptr<const std::vector<float>> external_transmittance;  // T at cos = i / 63
  float internal_reflectance = 0;
  float specular_sampling_weight = 0.5f;
};

void prepare(MitsubaPlasticBsdf& plastic);
void prepare(RoughPlasticBsdf& plastic);

// Mitsuba 3's `principled`: Burley's Disney BSDF in Mitsuba's parameterisation (principled.cpp
// there): a diffuse lobe with retro-reflection, flatness and sheen, weighted (1 - metallic)
// (1 - spec_trans); a GGX specular lobe whose Fresnel blends the dielectric's (eta) with
// Schlick's of the base colour (metallic) and of its tint (spec_tint); GGX transmission of
// weight (1 - metallic) spec_trans tinted by sqrt(base_color); a GTR1 clearcoat. Every scalar is
// a texture read as Mitsuba's eval_1; defaults are Mitsuba's. eta comes from `specular`
// (2 / (1 - sqrt(0.08 specular)) - 1) unless given.
struct PrincipledBsdf {
  static constexpr bool kTransmits = true;  // the back side sees the interface only
  Texture base_color{ConstantTexture{Color(0.5f)}};
  Texture roughness{ConstantTexture{Color(0.5f)}};
  Texture anisotropic{ConstantTexture{Color(0)}}, metallic{ConstantTexture{Color(0)}};
  Texture spec_trans{ConstantTexture{Color(0)}}, spec_tint{ConstantTexture{Color(0)}};
  Texture sheen{ConstantTexture{Color(0)}}, sheen_tint{ConstantTexture{Color(0)}};
  Texture flatness{ConstantTexture{Color(0)}};
  Texture clearcoat{ConstantTexture{Color(0)}}, clearcoat_gloss{ConstantTexture{Color(0)}};
  float eta = 1.5f;  // Mitsuba's specular = 0.5
  // Mitsuba's lobe sampling rates (relative weights of the lobes' choice).
  float specular_rate = 1, clearcoat_rate = 1, diffuse_rate = 1;
  bool anisotropic_given = false;  // the scene names `anisotropic`: the tangent frame matters
  bool spec_trans_given = false;   // it names `spec_trans`: it transmits (twosided refuses it)
};

// Mitsuba 3's `principledthin`: the same lobes on a thin sheet seen alike from both sides
// (principledthin.cpp there): diffuse reflection and transmission (diff_trans in [0, 2]),
// GGX reflection and a GGX "transmission" through the sheet (reflected and mirrored to the
// other side, its roughness scaled by 0.65 eta - 0.35; Burley 2015, fig. 15), weighted by
// spec_trans; no clearcoat, no metallic.
struct PrincipledThinBsdf {
  static constexpr bool kTransmits = true;
  Texture base_color{ConstantTexture{Color(0.5f)}};
  Texture roughness{ConstantTexture{Color(0.5f)}};
  Texture anisotropic{ConstantTexture{Color(0)}}, spec_trans{ConstantTexture{Color(0)}};
  Texture spec_tint{ConstantTexture{Color(0)}}, sheen{ConstantTexture{Color(0)}};
  Texture sheen_tint{ConstantTexture{Color(0)}}, flatness{ConstantTexture{Color(0)}};
  Texture diff_trans{ConstantTexture{Color(0)}};
  Texture eta{ConstantTexture{Color(1.5f)}};
  float specular_reflectance_rate = 1, specular_transmittance_rate = 1;
  float diffuse_reflectance_rate = 1, diffuse_transmittance_rate = 1;
  bool anisotropic_given = false;
};

struct Bsdf;

// Mitsuba 3's `blendbsdf`: (1 - w) f_first + w f_second, w the weight texture (as a scalar)
// clamped to [0, 1]. sample() picks one part by w and weighs its direction against the blend's
// value and pdf (one-sample MIS, as blendbsdf.cpp); a delta direction keeps its part's weight,
// its probability scaled by the part's. Each part sees the sides as it would alone.
struct BlendBsdf {
  static constexpr bool kTransmits = true;  // wo and wi on either side, handed to the parts
  Texture weight{ConstantTexture{Color(0.5f)}};
  std::shared_ptr<const Bsdf> first, second;
};

using BsdfModel =
    std::variant<DiffuseBsdf, MirrorBsdf, PlasticBsdf, PhongBsdf, BlinnPhongBsdf,
                 BlinnMicrofacetBsdf, DielectricBsdf, ThinDielectricBsdf, RoughDielectricBsdf,
                 ConductorBsdf, RoughConductorBsdf, MitsubaPlasticBsdf, RoughPlasticBsdf,
                 MitsubaPhongBsdf, PrincipledBsdf, PrincipledThinBsdf, BlendBsdf>;

// Mitsuba 3's `bumpmap` (bumpmap.cpp): the surface displaced along its shading normal by
// scale times the height texture; the shading normal is that of the displaced surface, from the
// texture's uv gradient (bump_map.cpp).
struct BumpMap {
  Texture height;
  float scale = 1;
};

// Mitsuba 3's `normalmap` (normalmap.cpp): the shading normal read from an RGB texture as
// 2 rgb - 1 in the unperturbed shading frame (x along dp/du), normalised (normal_map.cpp).
struct NormalMap {
  Texture normals;
};

// A bump or normal map: the BSDF is evaluated in the frame it gives (shading_frame.h), with
// Mitsuba's two options.
struct ShadingPerturbation {
  std::variant<BumpMap, NormalMap> map;
  // A perturbed normal facing away from wo is mirrored about the unperturbed one.
  bool flip_invalid_normals = true;
  // Estevez et al. 2019's shadowing of the perturbed facets (the bump terminator).
  bool shadowing = true;
};

struct Bsdf {
  Bsdf(BsdfModel model_ = DiffuseBsdf{}, bool two_sided_ = false,
       std::optional<Texture> opacity_ = std::nullopt)
      : model(std::move(model_)), two_sided(two_sided_), opacity(std::move(opacity_)) {}
  BsdfModel model;
  bool two_sided = false;  // Mitsuba's `twosided` wrapper: the front-side model on both sides
  // Mitsuba's `mask`: with probability 1 - opacity (its luminance, clamped to [0, 1]) the path
  // passes straight through (a delta "null" lobe of weight 1), else the model scatters.
  std::optional<Texture> opacity;
  std::optional<ShadingPerturbation> perturbation;  // a bumpmap or normalmap wrapper
};

struct BsdfSample {
  V3f wi;
  Color weight{0};  // f cos / pdf, or the delta lobe's reflectance
  float pdf = 0;    // for a delta lobe: the probability of having chosen it
  bool delta = false;
};

// The models (front side, wo.z > 0 and wi.z > 0 guaranteed by the dispatchers).
Color eval(const DiffuseBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const DiffuseBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const DiffuseBsdf&, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe);

Color eval(const MirrorBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const MirrorBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const MirrorBsdf&, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe);

Color eval(const PlasticBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const PlasticBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const PlasticBsdf&, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe);
// Probability that sample() picks the delta (coat) lobe for this wo.
float plastic_specular_probability(const PlasticBsdf&, float cos_wo);

Color eval(const PhongBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const PhongBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const PhongBsdf&, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe);

Color eval(const BlinnPhongBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const BlinnPhongBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const BlinnPhongBsdf&, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                 float u_lobe);

Color eval(const BlinnMicrofacetBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float pdf(const BlinnMicrofacetBsdf&, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> sample(const BlinnMicrofacetBsdf&, const V3f& wo, const TextureCoords& uv,
                                 const V2f& u, float u_lobe);

// Mitsuba 3's models (the dielectrics get wo and wi on either side, the others the front).
#define DARKROOM_DECLARE_BSDF(T)                                                              \
  Color eval(const T&, const V3f& wo, const V3f& wi, const TextureCoords& uv);                          \
  float pdf(const T&, const V3f& wo, const V3f& wi, const TextureCoords& uv);                           \
  std::optional<BsdfSample> sample(const T&, const V3f& wo, const TextureCoords& uv, const V2f& u,      \
                                   float u_lobe);
DARKROOM_DECLARE_BSDF(DielectricBsdf)
DARKROOM_DECLARE_BSDF(ThinDielectricBsdf)
DARKROOM_DECLARE_BSDF(RoughDielectricBsdf)
DARKROOM_DECLARE_BSDF(ConductorBsdf)
DARKROOM_DECLARE_BSDF(RoughConductorBsdf)
DARKROOM_DECLARE_BSDF(MitsubaPlasticBsdf)
DARKROOM_DECLARE_BSDF(RoughPlasticBsdf)
DARKROOM_DECLARE_BSDF(MitsubaPhongBsdf)
DARKROOM_DECLARE_BSDF(PrincipledBsdf)
DARKROOM_DECLARE_BSDF(PrincipledThinBsdf)
DARKROOM_DECLARE_BSDF(BlendBsdf)
#undef DARKROOM_DECLARE_BSDF
// Probability that sample() picks the delta coat lobe of Mitsuba's plastic for this wo.
float plastic_specular_probability(const MitsubaPlasticBsdf&, float cos_wo);

// Dispatchers over any side: wo and wi in the local frame of the surface's front side.
Color bsdf_eval(const Bsdf& bsdf, const V3f& wo, const V3f& wi, const TextureCoords& uv);
float bsdf_pdf(const Bsdf& bsdf, const V3f& wo, const V3f& wi, const TextureCoords& uv);
std::optional<BsdfSample> bsdf_sample(const Bsdf& bsdf, const V3f& wo, const TextureCoords& uv, const V2f& u,
                                      float u_lobe);
// True when the BSDF has only delta lobes (light sampling cannot help).
bool bsdf_is_delta(const Bsdf& bsdf);
// True when the model refracts or passes light to the other side (not allowed in `twosided`;
// a principled without spec_trans is reflective and may be two-sided).
bool bsdf_transmits(const BsdfModel& model);
// A colour for the albedo AOV: the model's reflectance parameter at uv.
Color bsdf_albedo(const Bsdf& bsdf, const TextureCoords& uv);

}  // namespace darkroom
