// Mitsuba's pixel filters by filter importance sampling: each filter is Mitsuba's function, its
// samples' weights average to the normalised filter's integrals (weights times a test function
// against quadrature), a rendered hard edge is the exact convolution of the step with the
// filter, partial renders still merge to the union, and the scene's defaults (gaussian in
// Mitsuba's files, box in torrey's) and parameters are read as each version names them.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/pixel_filter.h"
#include "renderer/rng.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

PixelFilter filter_of(PixelFilter::Type type) {
  PixelFilter f;
  f.type = type;
  if (type == PixelFilter::Type::Tent) f.radius = 1;
  if (type == PixelFilter::Type::Lanczos) f.radius = 3;
  return make_pixel_filter(f);
}

const PixelFilter::Type kTypes[] = {PixelFilter::Type::Box,      PixelFilter::Type::Tent,
                                    PixelFilter::Type::Gaussian, PixelFilter::Type::Mitchell,
                                    PixelFilter::Type::CatmullRom, PixelFilter::Type::Lanczos};

TEST(PixelFilterTest, FunctionsAreMitsubas) {
  const PixelFilter gaussian = filter_of(PixelFilter::Type::Gaussian);
  EXPECT_FLOAT_EQ(gaussian.radius, 2);  // 4 stddev
  EXPECT_NEAR(eval_filter(gaussian, 0), 1 - std::exp(-8.0), 1e-6);
  EXPECT_NEAR(eval_filter(gaussian, 0.5f), std::exp(-0.5) - std::exp(-8.0), 1e-6);
  EXPECT_EQ(eval_filter(gaussian, 2.01f), 0);
  const PixelFilter mitchell = filter_of(PixelFilter::Type::Mitchell);
  EXPECT_NEAR(eval_filter(mitchell, 0), (6 - 2.0 / 3) / 6, 1e-6);  // (6 - 2B) / 6
  EXPECT_NEAR(eval_filter(mitchell, 1), 1.0 / 18, 1e-6);  // B / 6
  EXPECT_LT(eval_filter(mitchell, 1.5f), 0);  // the negative lobe
  const PixelFilter catmull = filter_of(PixelFilter::Type::CatmullRom);
  EXPECT_NEAR(eval_filter(catmull, 0), 1, 1e-6);  // interpolating: 1 at 0, 0 at 1 and 2
  EXPECT_NEAR(eval_filter(catmull, 1), 0, 1e-6);
  const PixelFilter lanczos = filter_of(PixelFilter::Type::Lanczos);
  EXPECT_NEAR(eval_filter(lanczos, 0), 1, 1e-6);
  EXPECT_NEAR(eval_filter(lanczos, 1), 0, 1e-6);
  EXPECT_NEAR(eval_filter(lanczos, 0.5f), std::sin(kPi / 2) * std::sin(kPi / 6) / (kPi / 2 * kPi / 6), 1e-6);
  const PixelFilter tent = filter_of(PixelFilter::Type::Tent);
  EXPECT_NEAR(eval_filter(tent, 0.25f), 0.75, 1e-6);
  EXPECT_TRUE(filter_of(PixelFilter::Type::Box).unit_box());
}

TEST(PixelFilterTest, WeightedSamplesIntegrateTheNormalisedFilter) {
  // E[w g(o)] = (integral of f(x) f(y) g(x, y)) / F^2 for g = 1, x^2 and a step: Monte Carlo
  // against Simpson quadrature, within 4 standard errors.
  const auto tests = {+[](const V2f&) { return 1.0; }, +[](const V2f& o) { return double(o.x * o.x); },
                      +[](const V2f& o) { return o.x + 0.3 * o.y > 0.2 ? 1.0 : 0.0; }};
  for (PixelFilter::Type type : kTypes) {
    const PixelFilter f = filter_of(type);
    int which = 0;
    for (auto g : tests) {
      // The exact value by quadrature over the support.
      const int n = 600;
      const double h = 2.0 * f.radius / n;
      double exact = 0, norm = 0;
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const V2f o(float(-f.radius + (i + 0.5) * h), float(-f.radius + (j + 0.5) * h));
          const double w = double(eval_filter(f, o.x)) * eval_filter(f, o.y);
          exact += w * g(o);
          norm += w;
        }
      exact /= norm;
      double sum = 0, sum2 = 0;
      const int samples = 400000;
      for (int k = 0; k < samples; ++k) {
        Rng rng(11, 0, std::uint64_t(k));
        const FilterSample s = sample_filter(f, V2f(rng.next_float(), rng.next_float()));
        ASSERT_LE(std::fabs(s.offset.x), f.radius);
        ASSERT_LE(std::fabs(s.offset.y), f.radius);
        const double v = s.weight * g(s.offset);
        sum += v;
        sum2 += v * v;
      }
      const double mean = sum / samples;
      const double error = std::sqrt(std::max(0.0, sum2 / samples - mean * mean) / samples);
      EXPECT_NEAR(mean, exact, 4 * error + 2e-4) << int(type) << " test " << which;
      ++which;
    }
  }
}

TEST(PixelFilterTest, PositiveFiltersWeighEverySampleAlike) {
  // Over a region of constant radiance a pixel then has no noise from the filter, as Mitsuba's
  // splatted pixels have none: the weights' spread stays far below the 1e-4 variance floor of
  // Mitsuba's test. A negative-lobed filter's weights only keep their sign.
  for (PixelFilter::Type type : {PixelFilter::Type::Box, PixelFilter::Type::Tent,
                                 PixelFilter::Type::Gaussian}) {
    PixelFilter spec;
    spec.type = type;
    spec.radius = 1.5f;  // a box wider than the unit one, so that it is sampled from the table
    const PixelFilter f = make_pixel_filter(spec);
    double lo = 1e30, hi = -1e30;
    for (int k = 0; k < 100000; ++k) {
      Rng rng(5, 0, std::uint64_t(k));
      const FilterSample s = sample_filter(f, V2f(rng.next_float(), rng.next_float()));
      if (eval_filter(f, s.offset.x) * eval_filter(f, s.offset.y) < 1e-3f) continue;
      lo = std::min(lo, double(s.weight));
      hi = std::max(hi, double(s.weight));
    }
    EXPECT_GT(lo, 0.999) << int(type);
    EXPECT_LT(hi, 1.001) << int(type);
  }
  const PixelFilter mitchell = filter_of(PixelFilter::Type::Mitchell);
  for (int k = 0; k < 20000; ++k) {
    Rng rng(6, 0, std::uint64_t(k));
    const FilterSample s = sample_filter(mitchell, V2f(rng.next_float(), rng.next_float()));
    const float f = eval_filter(mitchell, s.offset.x) * eval_filter(mitchell, s.offset.y);
    if (std::fabs(f) > 1e-3f) {
      ASSERT_EQ(f > 0, s.weight > 0) << s.offset.x << ", " << s.offset.y;
    }
  }
}

class PixelFilterSceneTest : public TempDirTest {
 protected:
  // An orthographic camera over the film rectangle [-W/2, W/2] x [-H/2, H/2] (one unit a pixel),
  // an emitting half-plane x > `edge` of radiance 1 in front of it, the film's rfilter as given.
  Scene edge_scene(float edge, const std::string& rfilter, const std::string& version = "3.0.0") {
    const bool m3 = version[0] == '3';
    write_text(path("s.xml"), fmt::format(R"(<scene version="{0}">
  <integrator type="path"><integer name="{1}" value="1"/></integrator>
  <sensor type="orthographic">
    <transform name="{2}"><scale x="8" y="8"/>
      <{3} origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/>{4}</film>
  </sensor>
  <shape type="rectangle"><transform name="{2}"><scale value="50"/><translate x="{5}"/></transform>
    <emitter type="area"/></shape>
</scene>)",
                                          version, m3 ? "max_depth" : "maxDepth",
                                          m3 ? "to_world" : "toWorld", m3 ? "lookat" : "lookAt",
                                          rfilter, edge + 50));
    return load_scene(path("s.xml"));
  }
};

TEST_F(PixelFilterSceneTest, AHardEdgeRendersAsItsExactConvolutionWithTheFilter) {
  // Film column px (centre px + 1/2) looks at world x = px + 1/2 - 8 (the camera's frame maps
  // its +x to world -x, and the film's x runs against it). The expected pixel: the normalised
  // filter's mass on the lit side, by quadrature.
  for (const char* rfilter : {"<rfilter type=\"gaussian\"/>", "<rfilter type=\"mitchell\"/>",
                              "<rfilter type=\"lanczos\"><integer name=\"lobes\" value=\"2\"/></rfilter>",
                              "<rfilter type=\"tent\"><float name=\"radius\" value=\"1.5\"/></rfilter>"}) {
    const Scene scene = edge_scene(0, rfilter);
    ASSERT_TRUE(scene.warnings.empty()) << scene.warnings[0];
    RenderSettings settings;
    settings.spp = 4096;
    settings.crop = Window{4, 8, 8, 1};
    const Image image = render_scene(scene, settings).image;
    const PixelFilter& f = scene.filter;
    for (int px = 4; px < 12; ++px) {
      const double centre = px + 0.5 - 8;
      double lit = 0, total = 0;
      const int n = 4000;
      for (int i = 0; i < n; ++i) {
        const double o = -f.radius + (i + 0.5) * 2 * f.radius / n;
        const double w = eval_filter(f, float(o));
        total += w;
        if (centre + o > 0) lit += w;
      }
      const double exact = lit / total;
      // The per-pixel mean's error from its own samples (moment2 channel).
      const double m = image.at(px - 4, 0, 0), m2 = image.at(px - 4, 0, 3);
      const double error = std::sqrt(std::max(0.0, m2 - m * m) / settings.spp);
      EXPECT_NEAR(m, exact, 4 * error + 1e-3) << rfilter << " column " << px;
    }
  }
}

TEST_F(PixelFilterSceneTest, PartialRendersStillMergeToTheUnion) {
  const Scene scene = edge_scene(0.3f, "<rfilter type=\"gaussian\"/>");
  auto run = [&](std::int64_t offset, std::int64_t spp) {
    RenderSettings settings;
    settings.spp = spp;
    settings.sample_offset = offset;
    settings.seed = 5;
    return render_scene(scene, settings).image;
  };
  const Image a = run(0, 3), b = run(3, 5), all = run(0, 8);
  for (std::size_t i = 0; i < all.pixels.size(); ++i)
    EXPECT_NEAR((3.0 * a.pixels[i] + 5.0 * b.pixels[i]) / 8, all.pixels[i],
                1e-5 * std::max(1.0, std::fabs(double(all.pixels[i]))));
}

TEST_F(PixelFilterSceneTest, DefaultsAndParametersAsEachVersionNamesThem) {
  // No rfilter: Mitsuba's gaussian in Mitsuba 3 and 0.x files...
  EXPECT_EQ(edge_scene(0, "").filter.type, PixelFilter::Type::Gaussian);
  EXPECT_EQ(edge_scene(0, "", "0.6.0").filter.type, PixelFilter::Type::Gaussian);
  // ...torrey's uniform pixels (a box) in a scene bearing torrey's mark.
  write_text(path("t.xml"), R"(<scene version="0.6.0"><sensor type="perspective">
    <film type="hdrfilm"/></sensor><background><rgb name="radiance" value="1"/></background></scene>)");
  EXPECT_TRUE(load_scene(path("t.xml")).filter.unit_box());
  EXPECT_FLOAT_EQ(edge_scene(0, R"(<rfilter type="gaussian"><float name="stddev" value="0.25"/></rfilter>)")
                      .filter.radius, 1);
  EXPECT_FLOAT_EQ(edge_scene(0, R"(<rfilter type="box"><float name="radius" value="1.5"/></rfilter>)", "0.6.0")
                      .filter.radius, 1.5f);
  const Scene mitchell = edge_scene(0, R"(<rfilter type="mitchell"><float name="B" value="0.5"/>
    <float name="C" value="0.25"/></rfilter>)");
  EXPECT_FLOAT_EQ(mitchell.filter.b, 0.5f);
  EXPECT_FLOAT_EQ(mitchell.filter.c, 0.25f);
  // Mitsuba 3's box has no radius: reported unused, the box stays one pixel.
  const Scene box = edge_scene(0, R"(<rfilter type="box"><float name="radius" value="2"/></rfilter>)");
  EXPECT_TRUE(box.filter.unit_box());
  ASSERT_EQ(box.warnings.size(), 1u);
  EXPECT_NE(box.warnings[0].find("'radius' is not supported"), std::string::npos);
  write_text(path("u.xml"), R"(<scene version="3.0.0"><sensor type="perspective"><film type="hdrfilm">
    <rfilter type="blackman"/></film></sensor></scene>)");
  EXPECT_NE(load_error(path("u.xml")).find("u.xml:2: rfilter 'blackman' is not supported"),
            std::string::npos);
}

}  // namespace
}  // namespace darkroom::testing
