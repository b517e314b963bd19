// Properties of light sampling (renderer/lights.h, renderer/spherical_triangle.h): the spherical
// triangle's solid angle and uniform density, the light choice's probabilities against how often
// each light is drawn, and the density of every light sample against LightSet::pdf of the same
// point as a BSDF-sampled ray finds it (the equality that makes the two MIS weights sum to one).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "renderer/embree_scene.h"
#include "renderer/lights.h"
#include "renderer/rng.h"
#include "renderer/spherical_triangle.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPiD = 3.14159265358979323846;
using V3d = Imath::V3d;

// Solid angle of a triangle seen from ref, in double: the angle excess of its spherical triangle
// (Girard's theorem), the angles from the great circles' normals.
double solid_angle_by_excess(const V3f& p0, const V3f& p1, const V3f& p2, const V3f& ref) {
  const std::array<V3d, 3> v = {V3d(p0 - ref).normalized(), V3d(p1 - ref).normalized(),
                                V3d(p2 - ref).normalized()};
  double sum = 0;
  for (int i = 0; i < 3; ++i) {
    const V3d& a = v[i];
    const V3d& b = v[(i + 1) % 3];
    const V3d& c = v[(i + 2) % 3];
    const V3d to_b = (b - a * (a ^ b)).normalized(), to_c = (c - a * (a ^ c)).normalized();
    sum += std::acos(std::clamp(to_b ^ to_c, -1.0, 1.0));
  }
  return sum - kPiD;
}

// Where o + t d meets the triangle's plane, as barycentrics (b1, b2) and t.
bool hit_triangle(const V3f& p0, const V3f& p1, const V3f& p2, const V3f& o, const V3f& d,
                  double& b1, double& b2) {
  const V3d e1 = V3d(p1 - p0), e2 = V3d(p2 - p0), dd = V3d(d), s = V3d(o - p0);
  const V3d h = dd % e2;
  const double det = e1 ^ h;
  if (det == 0) return false;
  b1 = (s ^ h) / det;
  const V3d q = s % e1;
  b2 = (dd ^ q) / det;
  return (e2 ^ q) / det > 0;
}

struct Case {
  V3f p0, p1, p2, ref;
};
const std::vector<Case>& triangle_cases() {
  static const std::vector<Case> cases = {
      {V3f(1, 0, 0), V3f(0, 1, 0), V3f(0, 0, 1), V3f(0, 0, 0)},        // an octant: pi / 2
      {V3f(-1, -1, 1), V3f(1, -1, 1), V3f(0, 2, 1), V3f(0.2f, 0, 0)},  // above, large
      {V3f(-1, -1, 0.05f), V3f(1, -1, 0.05f), V3f(1, 1, 0.05f), V3f(0.9f, 0.3f, 0)},  // near plane
      {V3f(0, 0, 1), V3f(4, 0, 1), V3f(0, 3, 1), V3f(-2, -1, 0.3f)},   // off to the side
  };
  return cases;
}

TEST(SphericalTriangleTest, SolidAngleIsTheAngleExcess) {
  for (const Case& c : triangle_cases()) {
    const auto t = spherical_triangle(c.p0, c.p1, c.p2, c.ref);
    ASSERT_TRUE(t);
    EXPECT_NEAR(t->solid_angle, solid_angle_by_excess(c.p0, c.p1, c.p2, c.ref),
                1e-5 * t->solid_angle + 1e-6);
  }
  EXPECT_NEAR(spherical_triangle(V3f(1, 0, 0), V3f(0, 1, 0), V3f(0, 0, 1), V3f(0))->solid_angle,
              kPiD / 2, 1e-6);
  // In the triangle's plane there is nothing to sample by solid angle.
  EXPECT_FALSE(spherical_triangle(V3f(1, 0, 0), V3f(2, 0, 0), V3f(1, 1, 0), V3f(0)));
}

// The rule from a light's per-triangle data (longest edge squared, distance to the unit-normal
// plane) decides as the rule from the vertices does, wherever the two sides differ by more than
// float rounding.
TEST(SphericalTriangleTest, PerTriangleRuleDecidesAsTheVertexRule) {
  Rng rng(11, 0, 0);
  auto point = [&](float scale) {
    return V3f(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f) * scale;
  };
  int compared = 0, solid = 0;
  for (int i = 0; i < 20000; ++i) {
    const V3f p0 = point(4), p1 = point(4), p2 = point(4), ref = point(12);
    const V3f n = cross(p1 - p0, p2 - p0);
    if (!(n.length() > 1e-3f)) continue;
    const float longest2 = longest_edge2(p0, p1, p2), distance = dot(normalize(n), p0 - ref);
    if (std::fabs(longest2 - distance * distance) < 1e-3f * longest2) continue;  // at the rule's edge
    ++compared;
    const bool by_vertices = prefer_solid_angle(p0, p1, p2, ref);
    solid += by_vertices;
    ASSERT_EQ(prefer_solid_angle(longest2, distance), by_vertices) << i;
  }
  EXPECT_GT(compared, 15000);
  EXPECT_GT(solid, compared / 10);  // both answers occur
  EXPECT_LT(solid, compared * 9 / 10);
}

TEST(SphericalTriangleTest, SamplesAreUniformOverTheTriangleByChiSquare) {
  // Split each triangle at its edges' midpoints into four; the samples that land in each must
  // follow its share of the solid angle (chi-square, 3 degrees of freedom, p = 0.999: 16.27).
  Rng rng(7, 0, 0);
  for (const Case& c : triangle_cases()) {
    const auto t = spherical_triangle(c.p0, c.p1, c.p2, c.ref);
    ASSERT_TRUE(t);
    const V3f m01 = (c.p0 + c.p1) / 2, m12 = (c.p1 + c.p2) / 2, m20 = (c.p2 + c.p0) / 2;
    const std::array<std::array<V3f, 3>, 4> parts = {{{c.p0, m01, m20}, {m01, c.p1, m12},
                                                      {m20, m12, c.p2}, {m01, m12, m20}}};
    const int n = 40000;
    std::array<int, 4> counts{};
    for (int i = 0; i < n; ++i) {
      const V2f u(rng.next_float(), rng.next_float());
      const V3f d = sample_spherical_triangle(*t, u);
      ASSERT_NEAR(d.length(), 1.0f, 1e-5f);
      double b1 = 0, b2 = 0;
      ASSERT_TRUE(hit_triangle(c.p0, c.p1, c.p2, c.ref, d, b1, b2));
      ASSERT_GE(b1, -1e-4);
      ASSERT_GE(b2, -1e-4);
      ASSERT_LE(b1 + b2, 1 + 1e-4);
      // The midpoint triangles in barycentrics: b1 > 1/2, b2 > 1/2, b0 > 1/2, else the middle.
      const int part = b1 + b2 < 0.5 ? 0 : b1 > 0.5 ? 1 : b2 > 0.5 ? 2 : 3;
      ++counts[part];
    }
    double chi2 = 0;
    for (int k = 0; k < 4; ++k) {
      const double share =
          solid_angle_by_excess(parts[k][0], parts[k][1], parts[k][2], c.ref) / t->solid_angle;
      const double expected = share * n;
      chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
    }
    EXPECT_LT(chi2, 16.27) << "triangle from (" << c.p0 << ") seen from (" << c.ref << ")";
  }
}

TEST(SphericalTriangleTest, IrradianceIsLambertsPolygonFormula) {
  // The cosine-weighted solid angle of a triangle, from uniform samples (omega times the mean
  // cosine), against Lambert's formula: E / L = 1/2 sum_i theta_i n . unit(v_i x v_i+1).
  Rng rng(11, 0, 0);
  const V3f normal(0, 0, 1);
  for (const Case& c : triangle_cases()) {
    const auto t = spherical_triangle(c.p0, c.p1, c.p2, c.ref);
    ASSERT_TRUE(t);
    const std::array<V3d, 3> v = {V3d(c.p0 - c.ref).normalized(), V3d(c.p1 - c.ref).normalized(),
                                  V3d(c.p2 - c.ref).normalized()};
    double exact = 0;
    for (int i = 0; i < 3; ++i) {
      const V3d& a = v[i];
      const V3d& b = v[(i + 1) % 3];
      exact += std::acos(std::clamp(a ^ b, -1.0, 1.0)) * ((a % b).normalized() ^ V3d(normal)) / 2;
    }
    exact = std::fabs(exact);
    const int n = 200000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      const double cosine = dot(normal, sample_spherical_triangle(*t, V2f(rng.next_float(), rng.next_float())));
      sum += cosine;
      sum2 += cosine * cosine;
    }
    const double mean = sum / n, standard_error = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(t->solid_angle * mean, exact, 4 * t->solid_angle * standard_error + 1e-6)
        << "triangle from (" << c.p0 << ") seen from (" << c.ref << ")";
  }
}

class LightSetTest : public TempDirTest {
 protected:
  Scene load(const std::string& body) {
    write_text(path("s.xml"), scene_xml(4, 4, "0,0,10", "0,0,0", "0,1,0", 30, body));
    return load_scene(path("s.xml"));
  }
};

// A floor, a quad lamp at height 3 facing it (1 x 0.8: from the floor, 3 away, area sampling;
// from within 1.28 of its plane, solid-angle sampling), a small sphere and a disk, a point
// light and a directional light.
const char* kLights = R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="10"/></transform>
    <bsdf type="diffuse"/></shape>
  <shape type="rectangle"><transform name="toWorld"><scale x="0.5" y="0.4" z="1"/>
      <rotate x="1" angle="180"/><translate z="3"/></transform>
    <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>
  <shape type="sphere"><point name="center" x="3" y="2" z="1"/><float name="radius" value="0.3"/>
    <emitter type="area"><rgb name="radiance" value="20"/></emitter></shape>
  <shape type="disk"><transform name="toWorld"><rotate x="1" angle="180"/>
      <translate x="-3" y="-2" z="1.5"/></transform>
    <emitter type="area"><rgb name="radiance" value="5"/></emitter></shape>
  <emitter type="point"><point name="position" x="0" y="4" z="2"/>
    <rgb name="intensity" value="4"/></emitter>
  <emitter type="directional"><vector name="direction" value="0.2,0.1,-1"/>
    <rgb name="irradiance" value="1"/></emitter>
  <emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>)";

TEST_F(LightSetTest, ChoiceProbabilitiesSumToOneAndMatchTheSamplingFrequency) {
  const Scene scene = load(kLights);
  const LightSet lights(scene);
  ASSERT_EQ(lights.size(), 5u);  // three shapes, the point and the directional light
  double sum = 0;
  for (std::size_t i = 0; i < lights.size(); ++i) sum += lights.choice_probability(i);
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // Which light a sample came from: its shape, or the point (delta, finite) or the directional
  // light (delta, at infinity). From a point that every light reaches with pdf > 0.
  const V3f ref(0.1f, 0.2f, 0.1f);
  const int n = 100000;
  std::array<int, 5> counts{};
  Rng rng(3, 0, 0);
  for (int i = 0; i < n; ++i) {
    const float choice = rng.next_float();
    const LightSample ls = lights.sample(ref, choice, V2f(rng.next_float(), rng.next_float()));
    ASSERT_GT(ls.pdf, 0);
    const int light = ls.shape >= 1 ? ls.shape - 1 : ls.infinite ? 4 : 3;
    ++counts[light];
    if (ls.delta) {
      EXPECT_FLOAT_EQ(ls.pdf, lights.choice_probability(light));
    }
  }
  double chi2 = 0;
  for (int k = 0; k < 5; ++k) {
    const double expected = lights.choice_probability(k) * n;
    chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
  }
  EXPECT_LT(chi2, 18.47);  // 4 degrees of freedom, p = 0.999
}

TEST_F(LightSetTest, EverySampleDensityEqualsThePdfOfTheSamePointFoundByARay) {
  // Light sampling's density of each sample and LightSet::pdf at the point a ray from ref along
  // the sample's direction hits: equal, so w_light + w_bsdf = 1 for the power heuristic. From
  // points near the lamp (solid-angle sampling of its triangles), under it and far from it.
  const Scene scene = load(kLights);
  const LightSet lights(scene);
  const EmbreeScene embree(scene);
  Rng rng(5, 0, 0);
  int checked = 0, near_lamp = 0, far_lamp = 0;
  for (const V3f& ref : {V3f(0.1f, 0.2f, 0.1f), V3f(0.3f, 0.2f, 2.8f), V3f(1.2f, 0.5f, 2.95f),
                         V3f(-8, 7, 0.4f), V3f(0, 0, 2.99f), V3f(0.45f, -0.3f, 2.3f)}) {
    for (int i = 0; i < 2000; ++i) {
      const LightSample ls =
          lights.sample(ref, rng.next_float(), V2f(rng.next_float(), rng.next_float()));
      if (!(ls.pdf > 0) || ls.delta || ls.shape < 0) continue;
      RayHit hit;
      if (!embree.intersect(ref, ls.wi, ls.distance * 1.001f, hit) || hit.shape != ls.shape)
        continue;  // hidden behind another light: no BSDF-sampled ray finds it there
      const SurfacePoint sp = embree.surface(hit, ref, ls.wi);
      const float pdf = lights.pdf(hit.shape, hit.primitive, ref, sp);
      ASSERT_NEAR(pdf, ls.pdf, 2e-3f * ls.pdf) << "shape " << hit.shape << " from (" << ref << ")";
      ++checked;
      if (hit.shape == 1)
        ++(prefer_solid_angle(V3f(-0.5f, -0.4f, 3), V3f(0.5f, -0.4f, 3), V3f(0.5f, 0.4f, 3), ref)
               ? near_lamp
               : far_lamp);
    }
  }
  EXPECT_GT(checked, 3000);
  EXPECT_GT(near_lamp, 500);
  EXPECT_GT(far_lamp, 200);
}

TEST_F(LightSetTest, LightSamplesOfARectangleGiveItsExactIrradiance) {
  // E = sum Le cos / pdf over light samples alone, at the centre under a 2 x 1 rectangle lamp at
  // height h (Howell's B-3 as in DirectLightingTest.RectangleLightFormFactor), by solid angle
  // (h = 0.3, 1.5) and by area (h = 3).
  for (const double h : {0.3, 1.5, 3.0}) {
    const Scene scene = load(fmt::format(R"(<shape type="rectangle"><transform name="toWorld">
        <scale x="1" y="0.5" z="1"/><rotate x="1" angle="180"/><translate z="{}"/></transform>
      <emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>)", h));
    const LightSet lights(scene);
    const double x = 1 / h, y = 0.5 / h;
    const double exact = 4 * kPiD *
                         (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
                          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
                         (2 * kPiD);
    Rng rng(13, 0, 0);
    const int n = 400000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      const LightSample ls = lights.sample(V3f(0), rng.next_float(), V2f(rng.next_float(), rng.next_float()));
      const double e = ls.pdf > 0 ? ls.radiance.x * std::max(0.0f, ls.wi.z) / ls.pdf : 0;
      sum += e;
      sum2 += e * e;
    }
    const double mean = sum / n, standard_error = std::sqrt((sum2 / n - mean * mean) / n);
    EXPECT_NEAR(mean, exact, 4 * standard_error + 1e-5 * exact)
        << "h " << h << ": " << mean << " +- " << standard_error << ", exact " << exact;
  }
}

}  // namespace
}  // namespace darkroom::testing
