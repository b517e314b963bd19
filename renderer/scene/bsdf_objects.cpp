// Mitsuba's dielectric, conductor and rough BSDFs, Mitsuba 3's plastic, principled ones and
// blendbsdf from their XML objects, each parameter read with Mitsuba's default here. Where torrey (0.6 files) and
// Mitsuba 3 differ, SceneObject::mitsuba3 picks the meaning.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "renderer/bsdf/ior.h"
#include "renderer/scene/scene_builder.h"

namespace darkroom {

namespace {

std::string ior_names() {
  std::string names;
  for (const NamedIor& i : named_iors()) names += (names.empty() ? "" : ", ") + std::string(i.name);
  return names;
}

}  // namespace

double read_ior(SceneObject& o, const std::string& name, const std::string& fallback_name) {
  Property* p = o.find(name);
  if (p && !std::holds_alternative<std::string>(p->value)) return o.get_float(name, 0);
  std::string value = p ? o.get_string(name, "") : fallback_name;
  std::optional<double> ior = find_ior(value);
  if (!ior)
    fail_at(p ? p->where : o.where,
            fmt::format("'{}': unknown index of refraction '{}' (a number or one of: {})",
                        p ? p->spelled : name, value, ior_names()));
  if (!(*ior > 0))
    fail_at(p ? p->where : o.where, fmt::format("'{}' must be positive", p ? p->spelled : name));
  return *ior;
}

namespace {

float relative_ior(SceneObject& o, const char* int_default, bool must_differ) {
  double int_ior = read_ior(o, "int_ior", int_default);
  double ext_ior = read_ior(o, "ext_ior", "air");
  if (must_differ && int_ior == ext_ior)
    fail_at(o.where, fmt::format("bsdf '{}': int_ior and ext_ior must differ", o.type));
  return float(int_ior / ext_ior);
}

MicrofacetType read_distribution(SceneObject& o) {
  Property* p = o.find("distribution");
  std::string name = o.get_string("distribution", "beckmann");
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (name == "beckmann") return MicrofacetType::Beckmann;
  if (name == "ggx") return MicrofacetType::Ggx;
  fail_at(p ? p->where : o.where,
          fmt::format("microfacet distribution '{}' is not supported (beckmann, ggx)", name));
}

void read_sample_visible(BuildContext& ctx, SceneObject& o) {
  if (o.has("sample_visible") && !o.get_boolean("sample_visible", true))
    ctx.scene.warnings.push_back(fmt::format(
        "{}: sample_visible=false: visible normals are sampled anyway (same image, less noise)",
        o.find("sample_visible")->where.str()));
}

Roughness read_roughness(BuildContext& ctx, SceneObject& o) {
  Roughness r;
  r.type = read_distribution(o);
  read_sample_visible(ctx, o);
  const bool anisotropic = o.has("alpha_u") || o.has("alpha_v") ||
                           !o.children_with("texture", "alpha_u").empty() ||
                           !o.children_with("texture", "alpha_v").empty();
  const bool isotropic = o.has("alpha") || !o.children_with("texture", "alpha").empty();
  if (anisotropic) {
    if (isotropic) fail_at(o.where, "give either 'alpha' or 'alpha_u' and 'alpha_v', not both");
    if ((!o.has("alpha_u") && o.children_with("texture", "alpha_u").empty()) ||
        (!o.has("alpha_v") && o.children_with("texture", "alpha_v").empty()))
      fail_at(o.where, "both 'alpha_u' and 'alpha_v' must be given");
    r.alpha_u = build_scalar_texture_parameter(ctx, o, "alpha_u", 0.1f);
    r.alpha_v = build_scalar_texture_parameter(ctx, o, "alpha_v", 0.1f);
    r.anisotropic = true;
  } else {
    r.alpha_u = r.alpha_v = build_scalar_texture_parameter(ctx, o, "alpha", 0.1f);
  }
  return r;
}

std::string conductor_names() {
  std::string names = "none";
  for (const NamedConductor& c : named_conductors()) names += ", " + std::string(c.name);
  return names;
}

// eta and k: a named material or explicit values. Mitsuba 3 defaults to "none" (a 100% mirror)
// and refuses both at once; Mitsuba 0.6 defaulted to "Cu", let eta / k override the material's
// and divided both by the outside's IOR ext_eta (default air).
void read_complex_ior(SceneObject& o, Color& eta, Color& k) {
  Property* p = o.find("material");
  const std::string material = o.get_string("material", o.mitsuba3 ? "none" : "Cu");
  eta = Color(0);
  k = Color(1);
  if (material != "none") {
    if (o.mitsuba3 && (o.has("eta") || o.has("k")))
      fail_at(o.where, "give either 'material' or 'eta' and 'k', not both");
    const NamedConductor* c = find_conductor(material);
    if (!c)
      fail_at(p ? p->where : o.where,
              fmt::format("unknown conductor material '{}' (one of: {})", material,
                          conductor_names()));
    eta = c->eta;
    k = c->k;
  }
  eta = o.get_color("eta", eta);
  k = o.get_color("k", k);
  if (!o.mitsuba3) {
    double ext = read_ior(o, "ext_eta", "air");
    eta /= float(ext);
    k /= float(ext);
  }
}

template <typename T>
T read_dielectric(BuildContext& ctx, SceneObject& o, bool must_differ) {
  T b;
  b.eta = relative_ior(o, "bk7", must_differ);
  b.specular_reflectance = build_texture_parameter(ctx, o, "specular_reflectance", Color(1));
  b.specular_transmittance = build_texture_parameter(ctx, o, "specular_transmittance", Color(1));
  return b;
}

// Mitsuba's get_flag (principledhelpers.h): a lobe is on when the scene names its parameter,
// unless as the number 0.
bool names_lobe(SceneObject& o, const std::string& name) {
  if (!o.children_with("texture", name).empty()) return true;
  Property* p = o.find(name);
  return p && !(std::holds_alternative<double>(p->value) && std::get<double>(p->value) == 0);
}

float sampling_rate(SceneObject& o, const std::string& name) {
  const double rate = o.get_float(name, 1);
  if (!(rate >= 0)) fail_at(o.where, fmt::format("'{}' must be >= 0", name));
  return float(rate);
}

PrincipledBsdf read_principled(BuildContext& ctx, SceneObject& o) {
  PrincipledBsdf b;
  b.base_color = build_texture_parameter(ctx, o, "base_color", Color(0.5f));
  b.roughness = build_scalar_texture_parameter(ctx, o, "roughness", 0.5f);
  b.anisotropic_given = names_lobe(o, "anisotropic");
  b.spec_trans_given = names_lobe(o, "spec_trans");
  b.anisotropic = build_scalar_texture_parameter(ctx, o, "anisotropic", 0);
  b.spec_trans = build_scalar_texture_parameter(ctx, o, "spec_trans", 0);
  b.sheen = build_scalar_texture_parameter(ctx, o, "sheen", 0);
  b.sheen_tint = build_scalar_texture_parameter(ctx, o, "sheen_tint", 0);
  b.flatness = build_scalar_texture_parameter(ctx, o, "flatness", 0);
  b.spec_tint = build_scalar_texture_parameter(ctx, o, "spec_tint", 0);
  b.metallic = build_scalar_texture_parameter(ctx, o, "metallic", 0);
  b.clearcoat = build_scalar_texture_parameter(ctx, o, "clearcoat", 0);
  b.clearcoat_gloss = build_scalar_texture_parameter(ctx, o, "clearcoat_gloss", 0);
  b.specular_rate = sampling_rate(o, "main_specular_sampling_rate");
  b.clearcoat_rate = sampling_rate(o, "clearcoat_sampling_rate");
  b.diffuse_rate = sampling_rate(o, "diffuse_reflectance_sampling_rate");
  // eta and specular are one parameter in two forms (Mitsuba's principled.cpp).
  if (o.has("eta") && o.has("specular"))
    fail_at(o.where, "principled: give either 'eta' or 'specular', not both");
  if (o.has("eta")) {
    b.eta = float(o.get_float("eta", 1.5));
    if (!(b.eta > 0)) fail_at(o.where, "principled: 'eta' must be positive");
    if (b.spec_trans_given && b.eta == 1) b.eta = 1.001f;  // no interface to refract at
  } else {
    double specular = o.get_float("specular", 0.5);
    if (!(specular >= 0 && specular < 12.5))
      fail_at(o.where, "principled: 'specular' must be in [0, 12.5)");
    if (b.spec_trans_given && specular == 0) specular = 1e-3;
    b.eta = float(2 / (1 - std::sqrt(0.08 * specular)) - 1);
  }
  return b;
}

PrincipledThinBsdf read_principled_thin(BuildContext& ctx, SceneObject& o) {
  PrincipledThinBsdf b;
  b.base_color = build_texture_parameter(ctx, o, "base_color", Color(0.5f));
  b.roughness = build_scalar_texture_parameter(ctx, o, "roughness", 0.5f);
  b.anisotropic_given = names_lobe(o, "anisotropic");
  b.anisotropic = build_scalar_texture_parameter(ctx, o, "anisotropic", 0);
  b.spec_trans = build_scalar_texture_parameter(ctx, o, "spec_trans", 0);
  b.spec_tint = build_scalar_texture_parameter(ctx, o, "spec_tint", 0);
  b.sheen = build_scalar_texture_parameter(ctx, o, "sheen", 0);
  b.sheen_tint = build_scalar_texture_parameter(ctx, o, "sheen_tint", 0);
  b.flatness = build_scalar_texture_parameter(ctx, o, "flatness", 0);
  b.diff_trans = build_scalar_texture_parameter(ctx, o, "diff_trans", 0);
  b.eta = build_scalar_texture_parameter(ctx, o, "eta", 1.5f);
  b.specular_reflectance_rate = sampling_rate(o, "specular_reflectance_sampling_rate");
  b.specular_transmittance_rate = sampling_rate(o, "specular_transmittance_sampling_rate");
  b.diffuse_reflectance_rate = sampling_rate(o, "diffuse_reflectance_sampling_rate");
  b.diffuse_transmittance_rate = sampling_rate(o, "diffuse_transmittance_sampling_rate");
  return b;
}

BlendBsdf read_blend(BuildContext& ctx, SceneObject& o) {
  auto parts = o.children_with("bsdf");
  if (parts.size() != 2)
    fail_at(o.where, fmt::format("blendbsdf needs exactly two nested BSDFs (has {})", parts.size()));
  if (!o.has("weight") && o.children_with("texture", "weight").empty())
    fail_at(o.where, "blendbsdf needs a 'weight' (a number or a texture)");
  BlendBsdf b;
  b.weight = build_scalar_texture_parameter(ctx, o, "weight", 0.5f);
  b.first = std::make_shared<const Bsdf>(make_bsdf(ctx, *parts[0]));
  b.second = std::make_shared<const Bsdf>(make_bsdf(ctx, *parts[1]));
  for (const auto& part : {b.first, b.second})
    if (part->perturbation)
      fail_at(o.where, "a bumpmap or normalmap inside blendbsdf is not supported (wrap the "
                       "blendbsdf in it instead)");
  return b;
}

}  // namespace

std::optional<BsdfModel> build_mitsuba_bsdf(BuildContext& ctx, SceneObject& o) {
  const std::string& type = o.type;
  if (type == "dielectric") return read_dielectric<DielectricBsdf>(ctx, o, false);
  if (type == "thindielectric") return read_dielectric<ThinDielectricBsdf>(ctx, o, false);
  if (type == "roughdielectric") {
    auto b = read_dielectric<RoughDielectricBsdf>(ctx, o, true);
    b.roughness = read_roughness(ctx, o);
    return b;
  }
  if (type == "conductor") {
    ConductorBsdf b;
    read_complex_ior(o, b.eta, b.k);
    b.specular_reflectance = build_texture_parameter(ctx, o, "specular_reflectance", Color(1));
    return b;
  }
  if (type == "roughconductor") {
    RoughConductorBsdf b;
    read_complex_ior(o, b.eta, b.k);
    b.roughness = read_roughness(ctx, o);
    b.specular_reflectance = build_texture_parameter(ctx, o, "specular_reflectance", Color(1));
    return b;
  }
  if (type == "mirror" && o.mitsuba3)
    fail_at(o.where,
            "bsdf 'mirror' is torrey's (Mitsuba 0.6 files); Mitsuba 3 has none: use 'conductor'");
  if (type == "plastic" && !o.torrey) {  // Mitsuba 3's, and Mitsuba 0.6's (the same model)
    MitsubaPlasticBsdf b;
    b.eta = relative_ior(o, "polypropylene", false);
    b.diffuse = build_texture_parameter(ctx, o, "diffuse_reflectance", Color(0.5f));
    b.specular = build_texture_parameter(ctx, o, "specular_reflectance", Color(1));
    b.nonlinear = o.get_boolean("nonlinear", false);
    prepare(b);
    return b;
  }
  if (type == "principled") return read_principled(ctx, o);
  if (type == "blendbsdf") return read_blend(ctx, o);
  if (type == "principledthin") return read_principled_thin(ctx, o);
  if (type == "roughplastic") {
    RoughPlasticBsdf b;
    b.eta = relative_ior(o, "polypropylene", true);
    b.diffuse = build_texture_parameter(ctx, o, "diffuse_reflectance", Color(0.5f));
    b.specular = build_texture_parameter(ctx, o, "specular_reflectance", Color(1));
    b.nonlinear = o.get_boolean("nonlinear", false);
    b.distribution.type = read_distribution(o);
    read_sample_visible(ctx, o);
    if (o.has("alpha_u") || o.has("alpha_v"))
      fail_at(o.where, "roughplastic is isotropic: 'alpha_u' / 'alpha_v' are not supported");
    if (!o.children_with("texture", "alpha").empty())
      fail_at(o.where, "roughplastic takes a constant 'alpha' (Mitsuba tabulates it), not a texture");
    double alpha = o.get_float("alpha", 0.1);
    if (!(alpha >= 0)) fail_at(o.where, "roughplastic: alpha must be >= 0");
    b.distribution.alpha_u = b.distribution.alpha_v = std::max(1e-4f, float(alpha));
    prepare(b);
    return b;
  }
  return std::nullopt;
}

}  // namespace darkroom
