// Bump and normal maps (Mitsuba 3's bumpmap and normalmap): a bilinear bitmap's uv gradient
// against finite differences of its lookup; a bump map's normal against the closed-form normal
// of the displaced plane, turning with the surface; a normal map's frame from its colour;
// flip_invalid_normals; Estevez et al.'s shadowing term in closed form and finite at grazing
// angles; the perturbed BSDF's sampled weights against the integral of its evaluation (the
// nested models' pdfs are unchanged, their chi-square tests hold); energy bounds; the parser's
// refusals. The perturbed BSDF is not reciprocal (the shadowing term depends on the light's
// direction only, as in Mitsuba), so reciprocity is not asked of it.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "common/image_io.h"
#include "renderer/bsdf/shading_frame.h"
#include "renderer/rng.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

void expect_near(const V3f& a, const V3f& b, float tolerance, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tolerance) << what;
  EXPECT_NEAR(a.y, b.y, tolerance) << what;
  EXPECT_NEAR(a.z, b.z, tolerance) << what;
}

V3f direction(float theta, float phi) {
  return V3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
}

V3f random_unit(Rng& rng) {
  const float z = 2 * rng.next_float() - 1;
  return direction(std::acos(z), 2 * kPi * rng.next_float());
}

BitmapTexture bitmap(int width, int height, const std::vector<Color>& texels) {
  BitmapTexture t;
  t.width = width;
  t.height = height;
  t.texels = std::make_shared<const std::vector<Color>>(texels);
  return t;
}

// The point (u, v) of a plane with dp/du = (2, 0, 0), dp/dv = (0, 2, 0) and normal +z (the
// `rectangle` shape's parameterisation).
SurfacePoint plane_point(const V2f& uv) {
  SurfacePoint sp;
  sp.p = V3f(2 * uv.x - 1, 2 * uv.y - 1, 0);
  sp.ng = sp.ns = V3f(0, 0, 1);
  sp.uv = uv;
  sp.dpdu = V3f(2, 0, 0);
  sp.dpdv = V3f(0, 2, 0);
  return sp;
}

// A rotation taking +z to `axis` (any one), applied to the plane point: the same surface turned.
SurfacePoint turned(const SurfacePoint& sp, const Frame& rotation) {
  SurfacePoint out = sp;
  out.p = rotation.to_world(sp.p);
  out.ng = rotation.to_world(sp.ng);
  out.ns = rotation.to_world(sp.ns);
  out.dpdu = rotation.to_world(sp.dpdu);
  out.dpdv = rotation.to_world(sp.dpdv);
  return out;
}

Bsdf perturbed(BsdfModel model, std::variant<BumpMap, NormalMap> map, bool shadowing = true,
               bool flip = true) {
  Bsdf bsdf{std::move(model), false, std::nullopt};
  ShadingPerturbation p;
  p.map = std::move(map);
  p.shadowing = shadowing;
  p.flip_invalid_normals = flip;
  bsdf.perturbation = p;
  return bsdf;
}

// A normal map of one colour: the normal normalize(2 rgb - 1) everywhere.
NormalMap constant_normal(const V3f& n) {
  return NormalMap{ConstantTexture{Color((n.x + 1) / 2, (n.y + 1) / 2, (n.z + 1) / 2)}};
}

TEST(TextureGradientTest, BilinearGradientIsTheDerivativeOfTheLookup) {
  // A non-square bitmap under a to_uv that shears, scales and moves, with repeat wrapping:
  // central differences of the bilinear lookup (exact for its quadratic pieces) inside texel
  // cells, against eval_texture_gradient.
  Rng rng(3, 0, 0);
  std::vector<Color> texels;
  for (int i = 0; i < 5 * 3; ++i)
    texels.push_back(Color(rng.next_float(), rng.next_float(), rng.next_float()));
  BitmapTexture t = bitmap(5, 3, texels);
  M44f m;  // row vectors: u' = 1.5 u + 0.4 v + 0.1, v' = -0.3 u + 2 v + 0.7
  m[0][0] = 1.5f, m[1][0] = 0.4f, m[3][0] = 0.1f;
  m[0][1] = -0.3f, m[1][1] = 2.0f, m[3][1] = 0.7f;
  t.to_uv = m;
  const M44f inverse = m.inverse();
  const Texture texture = t;
  const float h = 1e-3f;
  for (int i = 0; i < 200; ++i) {
    // A point well inside a texel cell (between four texel centres), cells -3..7 wide.
    const float x = float(int(rng.next_float() * 10) - 3) + 0.5f + 0.2f + 0.6f * rng.next_float();
    const float y = float(int(rng.next_float() * 6) - 2) + 0.5f + 0.2f + 0.6f * rng.next_float();
    const V3f mapped = transform_point(inverse, V3f(x / 5, y / 3, 0));
    const V2f uv(mapped.x, mapped.y);
    auto f = [&](float du, float dv) {
      return luminance(eval_texture(texture, V2f(uv.x + du, uv.y + dv)));
    };
    const V2f g = eval_texture_gradient(texture, uv);
    EXPECT_NEAR(g.x, (f(h, 0) - f(-h, 0)) / (2 * h), 2e-2f) << x << " " << y;
    EXPECT_NEAR(g.y, (f(0, h) - f(0, -h)) / (2 * h), 2e-2f) << x << " " << y;
  }
  // Piecewise constant lookups have no gradient.
  t.filter = TextureFilter::Nearest;
  EXPECT_EQ(eval_texture_gradient(Texture(t), V2f(0.3f, 0.6f)), V2f(0, 0));
  EXPECT_EQ(eval_texture_gradient(Texture(ConstantTexture{Color(0.7f)}), V2f(0.3f, 0.6f)),
            V2f(0, 0));
}

TEST(BumpMapTest, NormalIsThatOfTheDisplacedSurface) {
  // Height 0.1 i + 0.05 j at texel (i, j) of 4 x 4, clamped: inside, dh/du = 0.4, dh/dv = 0.2.
  std::vector<Color> texels;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) texels.push_back(Color(0.1f * i + 0.05f * j));
  BitmapTexture ramp = bitmap(4, 4, texels);
  ramp.wrap = TextureWrap::Clamp;
  for (float scale : {0.5f, 3.0f, -2.0f}) {
    const BumpMap map{ramp, scale};
    const SurfacePoint sp = plane_point(V2f(0.45f, 0.55f));
    // P(u, v) = (2u - 1, 2v - 1, scale h(u, v)): dP/du x dP/dv = (-2 su, -2 sv, 4).
    const float su = scale * 0.4f, sv = scale * 0.2f;
    const V3f expected = normalize(V3f(-2 * su, -2 * sv, 4));
    const V3f wo = normalize(V3f(0.1f, 0.2f, 1));
    const Frame local = bump_map_frame(map, sp, tangent_frame(sp), wo, false);
    expect_near(local.n, expected, 1e-5f, fmt::format("scale {}", scale));
    // Orthonormal and right-handed, the tangent in the plane of dp/du and the normal.
    EXPECT_NEAR(dot(local.s, local.n), 0, 1e-6f);
    expect_near(cross(local.s, local.t), local.n, 1e-5f, "handedness");
    EXPECT_NEAR(dot(local.s, cross(V3f(1, 0, 0), local.n)), 0, 1e-6f);
    EXPECT_GT(local.s.x, 0);
    // The same surface turned anywhere: the world normal turns with it.
    Rng rng(7, 0, std::uint64_t(scale * 10 + 100));
    for (int i = 0; i < 5; ++i) {
      const Frame rotation(random_unit(rng));
      const SurfacePoint moved = turned(sp, rotation);
      const Bsdf bsdf = perturbed(DiffuseBsdf{}, map);
      const ShadingFrame f = shading_frame(bsdf, moved, rotation.to_world(wo));
      expect_near(f.frame.n, rotation.to_world(expected), 1e-5f, "turned");
    }
  }
  // A constant height leaves the frame as it was.
  const Bsdf flat = perturbed(DiffuseBsdf{}, BumpMap{ConstantTexture{Color(0.3f)}, 5});
  const SurfacePoint sp = plane_point(V2f(0.2f, 0.7f));
  const ShadingFrame f = shading_frame(flat, sp, V3f(0, 0.6f, 0.8f));
  expect_near(f.frame.n, V3f(0, 0, 1), 1e-6f, "flat n");
  expect_near(f.frame.s, V3f(1, 0, 0), 1e-6f, "flat s");
  EXPECT_EQ(f.weight(normalize(V3f(0.9f, 0.1f, 0.05f))), 1.0f);
}

TEST(NormalMapTest, FrameFromTheColourAndFlippedWhenUnseen) {
  Rng rng(11, 0, 0);
  for (int i = 0; i < 200; ++i) {
    V3f n = random_unit(rng);
    n.z = std::fabs(n.z) + 0.05f;
    const NormalMap map = constant_normal(n);
    const SurfacePoint sp = plane_point(V2f(0.3f, 0.3f));
    const V3f wo = [&] {
      V3f w = random_unit(rng);
      w.z = std::fabs(w.z) + 1e-3f;
      return normalize(w);
    }();
    const Frame unflipped = normal_map_frame(map, sp, wo, false);
    expect_near(unflipped.n, normalize(n), 1e-5f, "normal");
    EXPECT_NEAR(dot(unflipped.s, unflipped.n), 0, 1e-5f);
    EXPECT_NEAR(dot(unflipped.s, cross(V3f(1, 0, 0), unflipped.n)), 0, 1e-5f);
    expect_near(cross(unflipped.s, unflipped.t), unflipped.n, 1e-5f, "handedness");
    // flip_invalid_normals: a normal wo does not see is mirrored about +z, and then it does.
    const Frame flipped = normal_map_frame(map, sp, wo, true);
    if (dot(wo, unflipped.n) <= 0) {
      expect_near(flipped.n, V3f(-unflipped.n.x, -unflipped.n.y, unflipped.n.z), 1e-5f, "flip");
      EXPECT_GT(dot(wo, flipped.n), 0);
    } else {
      expect_near(flipped.n, unflipped.n, 0, "kept");
    }
  }
  // (0.5, 0.5, 1) is the unperturbed normal.
  const Frame identity = normal_map_frame(constant_normal(V3f(0, 0, 1)),
                                          plane_point(V2f(0.5f, 0.5f)), V3f(0, 0, 1), true);
  expect_near(identity.n, V3f(0, 0, 1), 1e-6f, "identity n");
  expect_near(identity.s, V3f(1, 0, 0), 1e-6f, "identity s");
}

TEST(ShadowingTermTest, EstevezClosedFormAndLimits) {
  const SurfacePoint sp = plane_point(V2f(0.5f, 0.5f));
  for (float tilt : {0.1f, 0.4f, 1.2f}) {
    const Bsdf bsdf = perturbed(DiffuseBsdf{}, constant_normal(direction(tilt, 0.3f)));
    const ShadingFrame f = shading_frame(bsdf, sp, V3f(0, 0, 1));
    const float alpha2 = std::min(std::tan(tilt) * std::tan(tilt) / 8, 1.0f);
    for (float theta : {0.0f, 0.5f, 1.0f, 1.4f}) {
      const V3f wi = direction(theta, 0.3f);  // on the side the normal leans to: seen by both
      const float expected = 2 / (1 + std::sqrt(1 + alpha2 * std::tan(theta) * std::tan(theta)));
      EXPECT_NEAR(f.weight(wi), expected, 1e-5f) << tilt << " " << theta;
      EXPECT_LE(f.weight(wi), 1.0f);
    }
    // Below the perturbed horizon but above the unperturbed one (or the other way): nothing.
    const V3f between = direction(kPi / 2 - tilt / 2, 0.3f + kPi);
    EXPECT_EQ(f.weight(between), 0.0f) << tilt;
    // Without the shadowing function only that test remains.
    const Bsdf plain = perturbed(DiffuseBsdf{}, constant_normal(direction(tilt, 0.3f)), false);
    EXPECT_EQ(shading_frame(plain, sp, V3f(0, 0, 1)).weight(direction(1.0f, 0.3f)), 1.0f);
  }
}

TEST(ShadowingTermTest, FiniteAtGrazingAnglesOnRandomFrames) {
  // Bump maps of a random bitmap on randomly turned planes, lit from grazing directions: the
  // weight stays in [0, 1] (a normal a rounding error past unit length made it NaN).
  Rng rng(13, 0, 0);
  std::vector<Color> texels;
  for (int i = 0; i < 16 * 16; ++i) texels.push_back(Color(rng.next_float()));
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    // Tilted normals, and nearly unperturbed ones (whose length rounds past 1 most often).
    const Bsdf bsdf =
        perturbed(DiffuseBsdf{}, BumpMap{bitmap(16, 16, texels), i % 2 ? 0.002f : 1e-6f});
    const Frame rotation(random_unit(rng));
    const SurfacePoint sp = turned(plane_point(V2f(rng.next_float(), rng.next_float())), rotation);
    const ShadingFrame f = shading_frame(bsdf, sp, rotation.to_world(direction(0.5f, 0)));
    for (float cos_theta : {1e-3f, 1e-4f, -1e-4f}) {
      const float sin_theta = std::sqrt(1 - cos_theta * cos_theta),
                  phi = 2 * kPi * rng.next_float();
      const V3f wi =
          rotation.to_world(V3f(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta));
      const float w = f.weight(wi);
      ASSERT_TRUE(w >= 0 && w <= 1) << w << " at sample " << i;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6000);
}

// The integral over the sphere of the perturbed BSDF's value times |cos| times the frame's
// weight (what next-event estimation sums), by the midpoint rule in (theta, phi) about the
// unperturbed normal.
double albedo_by_quadrature(const Bsdf& bsdf, const ShadingFrame& f, const V3f& wo_world) {
  const V3f wo = f.to_local(wo_world);
  const int n_theta = 256, n_phi = 256;
  double sum = 0;
  for (int i = 0; i < n_theta; ++i)
    for (int j = 0; j < n_phi; ++j) {
      const float th = kPi * (i + 0.5f) / n_theta, ph = 2 * kPi * (j + 0.5f) / n_phi;
      const V3f wi_world = direction(th, ph);  // the plane's base frame is the world's
      const V3f wi = f.to_local(wi_world);
      sum += double(bsdf_eval(bsdf, wo, wi, V2f(0.5f, 0.5f)).y) * std::fabs(wi.z) *
             f.weight(wi_world) * std::sin(th) * (kPi / n_theta) * (2 * kPi / n_phi);
    }
  return sum;
}

TEST(PerturbedBsdfTest, SampledWeightsAverageTheIntegralOfTheEvaluation) {
  RoughConductorBsdf metal;
  metal.roughness = Roughness{MicrofacetType::Ggx, ConstantTexture{Color(0.3f)},
                              ConstantTexture{Color(0.1f)}, true};
  const std::vector<BsdfModel> models = {DiffuseBsdf{ConstantTexture{Color(1)}}, metal};
  const SurfacePoint sp = plane_point(V2f(0.5f, 0.5f));
  for (std::size_t m = 0; m < models.size(); ++m)
    for (bool shadowing : {true, false})
      for (float view : {0.3f, 1.2f}) {
        const Bsdf bsdf = perturbed(models[m], constant_normal(direction(0.5f, 1.0f)), shadowing);
        const V3f wo_world = direction(view, 2.0f);
        const ShadingFrame f = shading_frame(bsdf, sp, wo_world);
        const double exact = albedo_by_quadrature(bsdf, f, wo_world);
        // Energy: nothing reflects more than arrives.
        EXPECT_LE(exact, 1.0 + 1e-3) << m << " " << shadowing << " " << view;
        const V3f wo = f.to_local(wo_world);
        const int n = 200000;
        double sum = 0, sum2 = 0;
        for (int i = 0; i < n; ++i) {
          Rng rng(17, m, std::uint64_t(i));
          const V2f u(rng.next_float(), rng.next_float());
          const auto s = bsdf_sample(bsdf, wo, V2f(0.5f, 0.5f), u, rng.next_float());
          if (!s) continue;
          const double w = double(s->weight.y) * f.weight(f.to_world(s->wi));
          sum += w;
          sum2 += w * w;
        }
        const double mean = sum / n, error = std::sqrt((sum2 / n - mean * mean) / n);
        EXPECT_NEAR(mean, exact, 4 * error + 2e-3)
            << "model " << m << " shadowing " << shadowing << " view " << view;
      }
}

// A normal map that changes nothing, as Mitsuba's test scenes write it.
const std::string kIdentityNormals =
    "<texture type=\"rawconstant\" name=\"normalmap\">"
    "<vector name=\"value\" value=\"0.5, 0.5, 1\"/></texture>";

class PerturbationParserTest : public TempDirTest {
 protected:
  std::string error_of(const std::string& bsdf) {
    write_text(path("s.xml"), fmt::format("<scene version=\"3.0.0\"><shape type=\"sphere\">\n{}\n"
                                          "</shape></scene>",
                                          bsdf));
    return load_error(path("s.xml"));
  }
  Bsdf load(const std::string& bsdf) {
    write_text(path("s.xml"),
               fmt::format("<scene version=\"3.0.0\"><shape type=\"sphere\">{}</shape>"
                           "</scene>",
                           bsdf));
    Scene scene = load_scene(path("s.xml"));
    return scene.bsdfs.at(scene.shapes.at(0).bsdf);
  }
};

TEST_F(PerturbationParserTest, ReadsMitsubasParametersAndRefusesWhatItCannotModel) {
  write_image(path("h.exr"), Image::rgb(4, 4));
  const Bsdf bump = load(
      "<bsdf type=\"bumpmap\"><float name=\"scale\" value=\"0.25\"/>"
      "<boolean name=\"use_shadowing_function\" value=\"false\"/>"
      "<texture type=\"bitmap\" name=\"height\"><string name=\"filename\" value=\"h.exr\"/>"
      "</texture><bsdf type=\"diffuse\"/></bsdf>");
  ASSERT_TRUE(bump.perturbation);
  EXPECT_EQ(std::get<BumpMap>(bump.perturbation->map).scale, 0.25f);
  EXPECT_FALSE(bump.perturbation->shadowing);
  EXPECT_TRUE(bump.perturbation->flip_invalid_normals);
  EXPECT_TRUE(std::holds_alternative<DiffuseBsdf>(bump.model));
  const Bsdf normals = load(
      "<bsdf type=\"twosided\"><bsdf type=\"normalmap\">"
      "<boolean name=\"flip_invalid_normals\" value=\"false\"/>" +
      kIdentityNormals + "<bsdf type=\"roughconductor\"/></bsdf></bsdf>");
  ASSERT_TRUE(normals.perturbation);
  EXPECT_TRUE(normals.two_sided);
  EXPECT_FALSE(normals.perturbation->flip_invalid_normals);
  EXPECT_TRUE(std::holds_alternative<NormalMap>(normals.perturbation->map));

  std::string e = error_of(
      "<bsdf type=\"bumpmap\"><texture type=\"checkerboard\"/><bsdf type=\"diffuse\"/></bsdf>");
  EXPECT_NE(e.find("bumpmap: the height must be a bitmap"), std::string::npos) << e;
  e = error_of("<bsdf type=\"bumpmap\"><bsdf type=\"diffuse\"/></bsdf>");
  EXPECT_NE(e.find("s.xml:2: bumpmap needs exactly one nested <texture>"), std::string::npos) << e;
  e = error_of("<bsdf type=\"normalmap\"><bsdf type=\"diffuse\"/></bsdf>");
  EXPECT_NE(e.find("normalmap needs a <texture name=\"normalmap\">"), std::string::npos) << e;
  e = error_of("<bsdf type=\"normalmap\">" + kIdentityNormals + "<bsdf type=\"normalmap\">" +
               kIdentityNormals + "<bsdf type=\"diffuse\"/></bsdf></bsdf>");
  EXPECT_NE(e.find("one bumpmap or normalmap per BSDF"), std::string::npos) << e;
  e = error_of(
      "<bsdf type=\"blendbsdf\"><float name=\"weight\" value=\"0.5\"/><bsdf type=\"diffuse\"/>"
      "<bsdf type=\"normalmap\">" +
      kIdentityNormals + "<bsdf type=\"diffuse\"/></bsdf></bsdf>");
  EXPECT_NE(e.find("inside blendbsdf is not supported"), std::string::npos) << e;
}

}  // namespace
}  // namespace darkroom::testing
