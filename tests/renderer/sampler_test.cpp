// The Sobol sampler's properties (renderer/sampler.h): known points of the unscrambled sequence,
// the stratification that Owen scrambling must keep (one point per elementary interval), the
// scramble's nesting, the fallback to the independent stream, and what it buys on an analytic
// direct-light scene, where it also pins how the reported standard error relates to the real one.
#include "renderer/sampler.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <vector>

#include "renderer/merge/merge.h"
#include "tests/renderer/render_test_util.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

#define EXPECT_CONTAINS(text, needle) \
  EXPECT_NE(std::string(text).find(needle), std::string::npos) << (text)

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Sobol, FirstDimensionsAreTheKnownSequences) {
  // Dimension 0: van der Corput (bit reversal); dimension 1: polynomial x + 1, m_1 = 1, whose
  // direction numbers are 1/2, 3/4, 5/8, 15/16, ...
  const double first[8] = {0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875};
  const double second[8] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
  // Dimension 2: polynomial x^2 + x + 1, m = (1, 3).
  const double third[8] = {0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125};
  for (std::uint32_t i = 0; i < 8; ++i) {
    EXPECT_EQ(sobol_point(0, i) / 4294967296.0, first[i]) << i;
    EXPECT_EQ(sobol_point(1, i) / 4294967296.0, second[i]) << i;
    EXPECT_EQ(sobol_point(2, i) / 4294967296.0, third[i]) << i;
  }
}

// Whether the points (x[i], y[i]) put exactly one point into every elementary interval of
// area 1/n, 2^-a by 2^-(m-a), for n = 2^m: the (0, m, 2)-net property.
bool is_02_net(const std::vector<std::uint32_t>& x, const std::vector<std::uint32_t>& y) {
  const std::size_t n = x.size();
  int m = 0;
  while ((std::size_t(1) << m) < n) ++m;
  for (int a = 0; a <= m; ++a) {
    std::set<std::uint64_t> cells;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t cx = a == 0 ? 0 : x[i] >> (32 - a);
      const std::uint64_t cy = a == m ? 0 : y[i] >> (32 - (m - a));
      cells.insert((cx << 32) | cy);
    }
    if (cells.size() != n) return false;
  }
  return true;
}

TEST(Sobol, EveryDimensionIsStratifiedAndScramblingKeepsIt) {
  for (int d = 0; d < kSobolDimensions; ++d)
    for (int m : {1, 4, 8}) {
      const std::uint32_t n = 1u << m;
      for (std::uint32_t block : {0u, 3u}) {  // any aligned block of 2^m indices
        std::set<std::uint32_t> plain, scrambled;
        for (std::uint32_t i = block * n; i < (block + 1) * n; ++i) {
          plain.insert(sobol_point(d, i) >> (32 - m));
          scrambled.insert(owen_scramble(sobol_point(d, i), 0x1234567u * (d + 1)) >> (32 - m));
        }
        EXPECT_EQ(plain.size(), n) << "dimension " << d << ", 2^" << m;
        EXPECT_EQ(scrambled.size(), n) << "dimension " << d << ", 2^" << m;
      }
    }
}

TEST(Sobol, ShuffleMapsEveryAlignedBlockOntoAnAlignedBlock) {
  // What keeps a shuffled sequence's blocks nets: the 2^m indices of an aligned block go, one
  // to one, to the 2^m indices of one aligned block (which differs with the seed).
  Rng rng(3, 0, 0);
  for (int t = 0; t < 200; ++t) {
    const std::uint32_t seed = rng.next_u32();
    const int m = int(rng.next_u32() % 11);
    const std::uint32_t block = rng.next_u32() >> (m + 1);
    std::set<std::uint32_t> images, blocks;
    for (std::uint32_t i = 0; i < (1u << m); ++i) {
      const std::uint32_t shuffled = shuffle_index((block << m) | i, seed);
      images.insert(shuffled);
      blocks.insert(m == 0 ? shuffled : shuffled >> m);
    }
    ASSERT_EQ(images.size(), std::size_t(1) << m) << "seed " << seed << ", 2^" << m;
    ASSERT_EQ(blocks.size(), 1u) << "seed " << seed << ", 2^" << m;
  }
  std::set<std::uint32_t> first_blocks;
  for (std::uint32_t seed = 0; seed < 64; ++seed) first_blocks.insert(shuffle_index(0, seed * 977u) >> 4);
  EXPECT_GT(first_blocks.size(), 50u);
}

TEST(Sobol, FastPathEqualsScrambleOfThePoint) {
  Rng rng(11, 0, 0);
  for (int t = 0; t < 100000; ++t) {
    const int d = int(rng.next_u32() % kSobolDimensions);
    const std::uint32_t index = rng.next_u32() >> (rng.next_u32() % 32), seed = rng.next_u32();
    ASSERT_EQ(scrambled_sobol(d, index, seed), owen_scramble(sobol_point(d, index), seed))
        << d << " " << index << " " << seed;
  }
}

TEST(Sobol, OwenScrambleIsNested) {
  // Two values sharing their first k bits share them after the scramble, and differ in bit
  // k + 1 exactly when they did: the scramble flips a bit as a function of the bits above it.
  Rng rng(7, 0, 0);
  for (int t = 0; t < 20000; ++t) {
    const std::uint32_t seed = rng.next_u32(), x = rng.next_u32();
    const int k = int(rng.next_u32() % 32);
    const std::uint32_t y = x ^ (0x80000000u >> k) ^ ((rng.next_u32() >> k) >> 1);
    const std::uint32_t sx = owen_scramble(x, seed), sy = owen_scramble(y, seed);
    ASSERT_EQ(__builtin_clz(sx ^ sy), k)
        << fmt::format("x {:08x} y {:08x} seed {:08x}", x, y, seed);
  }
}

// The requests of one sample, in the integrator's pattern: the pixel position (2-D), then per
// bounce a light choice with its point, a lobe choice with its direction, and a roulette number.
// Per request: x, y (0 for 1-D ones) and the choice (0 where none).
struct Requests {
  std::vector<std::uint32_t> x, y, choice;
  std::vector<int> kind;  // 2: a 2-D point, 3: a choice with its point, 1: a 1-D number
};
std::uint32_t fixed_point(float u) { return std::uint32_t(double(u) * 4294967296.0); }
Requests requests_of(SamplerKind kind, std::uint64_t pixel, std::uint64_t sample, int bounces) {
  Sampler s(kind, 42, pixel, sample);
  Requests r;
  auto add = [&](int k, float x, float y, float choice) {
    r.kind.push_back(k);
    r.x.push_back(fixed_point(x));
    r.y.push_back(fixed_point(y));
    r.choice.push_back(fixed_point(choice));
  };
  const V2f pixel_position = s.next_2d();
  add(2, pixel_position.x, pixel_position.y, 0);
  for (int b = 0; b < bounces; ++b) {
    for (int twice = 0; twice < 2; ++twice) {
      const Sampler::ChoiceAndPoint u = s.next_choice_and_point();
      add(3, u.point.x, u.point.y, u.choice);
    }
    add(1, s.next_float(), 0, 0);
  }
  return r;
}

TEST(SobolSampler, EveryRequestIsStratifiedPerPixelAtAnyDepth) {
  // Every 2-D point (the pixel position, and the light point and BSDF direction of bounce 1,
  // 2, ... 12) of every power-of-two prefix and of any aligned block of a pixel's samples is a
  // (0, m, 2)-net; every choice and 1-D number puts one point in each interval of length 2^-m;
  // and the samples whose choice fell below 1/2 (one of two lights) have points forming a
  // (1, m - 1, 2)-net. At 24-bit floats the nets are checked to m = 10.
  const int bounces = 12;
  for (std::uint64_t pixel : {0ull, 977ull, 123456789ull}) {
    for (int m : {0, 1, 2, 5, 8, 10}) {
      for (std::uint64_t block : {0ull, 1ull, 6ull}) {
        const std::uint64_t n = 1ull << m;
        std::vector<Requests> all;
        for (std::uint64_t j = block * n; j < (block + 1) * n; ++j)
          all.push_back(requests_of(SamplerKind::Sobol, pixel, j, bounces));
        for (std::size_t q = 0; q < all[0].kind.size(); ++q) {
          const std::string where = fmt::format("pixel {}, request {}, 2^{} block {}", pixel, q, m,
                                                block);
          std::vector<std::uint32_t> x, y, chose_x, chose_y;
          std::set<std::uint32_t> cells, choice_cells;
          for (const Requests& r : all) {
            x.push_back(r.x[q]), y.push_back(r.y[q]);
            cells.insert(m == 0 ? 0 : r.x[q] >> (32 - m));
            choice_cells.insert(m == 0 ? 0 : r.choice[q] >> (32 - m));
            if (r.choice[q] < 0x80000000u) chose_x.push_back(r.x[q]), chose_y.push_back(r.y[q]);
          }
          if (all[0].kind[q] == 1) {
            EXPECT_EQ(cells.size(), n) << where;
            continue;
          }
          EXPECT_TRUE(is_02_net(x, y)) << where;
          if (all[0].kind[q] != 3) continue;
          EXPECT_EQ(choice_cells.size(), n) << where;
          if (m == 0) continue;
          ASSERT_EQ(chose_x.size(), n / 2) << where;
          // A (1, m - 1, 2)-net: pairs of points in the elementary intervals of area 2^(2-m).
          for (int a = 0; a <= m - 2; ++a) {
            std::map<std::uint64_t, int> count;
            for (std::size_t i = 0; i < chose_x.size(); ++i) {
              const std::uint64_t cx = a == 0 ? 0 : chose_x[i] >> (32 - a);
              const std::uint64_t cy = a == m - 2 ? 0 : chose_y[i] >> (32 - (m - 2 - a));
              ++count[(cx << 32) | cy];
            }
            for (const auto& [cell, c] : count) EXPECT_EQ(c, 2) << where << ", a " << a;
          }
        }
      }
    }
  }
  // The independent sampler is not stratified (the test above can fail).
  std::vector<std::uint32_t> x, y;
  for (std::uint64_t j = 0; j < 256; ++j) {
    Requests r = requests_of(SamplerKind::Independent, 0, j, 1);
    x.push_back(r.x[1]), y.push_back(r.y[1]);
  }
  EXPECT_FALSE(is_02_net(x, y));
}

TEST(SobolSampler, RequestsAreDecorrelated) {
  // Over 4096 samples of a pixel, no two numbers of a sample are correlated (every coordinate of
  // every request, choices included): the index shuffle and the per-request scramble seeds.
  // Without them (one seed for all) every correlation would be 1.
  const int n = 4096;
  std::vector<std::vector<double>> values;
  for (int j = 0; j < n; ++j) {
    Requests r = requests_of(SamplerKind::Sobol, 5, std::uint64_t(j), 3);
    std::vector<double> numbers;
    for (std::size_t q = 0; q < r.kind.size(); ++q) {
      numbers.push_back(r.x[q] / 4294967296.0);
      if (r.kind[q] >= 2) numbers.push_back(r.y[q] / 4294967296.0);
      if (r.kind[q] == 3) numbers.push_back(r.choice[q] / 4294967296.0);
    }
    values.resize(numbers.size());
    for (std::size_t v = 0; v < numbers.size(); ++v) values[v].push_back(numbers[v]);
  }
  for (std::size_t a = 0; a < values.size(); ++a)
    for (std::size_t b = a + 1; b < values.size(); ++b) {
      double sab = 0;
      for (int j = 0; j < n; ++j) sab += (values[a][j] - 0.5) * (values[b][j] - 0.5);
      // The correlation of two independent uniforms over n samples has a spread of 1/sqrt(n).
      EXPECT_LT(std::fabs(sab / n * 12), 5 / std::sqrt(double(n))) << a << " " << b;
    }
}

TEST(SobolSampler, ScramblesDifferPerPixelAndSeedAndStayUniform) {
  // Point 0 of each pixel is the scramble of the origin: uniform over pixels, different per seed.
  double sum[4] = {}, sum_sq[4] = {};
  const int pixels = 20000;
  int same_across_seeds = 0;
  for (int p = 0; p < pixels; ++p) {
    Sampler a(SamplerKind::Sobol, 1, std::uint64_t(p), 0),
        b(SamplerKind::Sobol, 2, std::uint64_t(p), 0);
    for (int d = 0; d < 4; ++d) {
      const double u = a.next_float();
      sum[d] += u;
      sum_sq[d] += u * u;
      same_across_seeds += u == b.next_float();
    }
  }
  for (int d = 0; d < 4; ++d) {
    EXPECT_NEAR(sum[d] / pixels, 0.5, 5 * std::sqrt(1.0 / 12 / pixels)) << d;
    EXPECT_NEAR(sum_sq[d] / pixels, 1.0 / 3, 5 * std::sqrt(4.0 / 45 / pixels)) << d;
  }
  EXPECT_LT(same_across_seeds, 10);
}

TEST(SobolSampler, FallsBackToTheIndependentStream) {
  // The independent sampler is renderer/rng.h's stream, number for number, a 2-D request taking
  // two consecutive numbers (x first); the Sobol one takes that stream for sample indices
  // beyond 32 bits.
  Sampler independent(SamplerKind::Independent, 9, 31, 5);
  Rng rng(9, 31, 5);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(independent.next_float(), rng.next_float());
  for (int i = 0; i < 10; ++i) {
    const V2f u = independent.next_2d();
    ASSERT_EQ(u.x, rng.next_float());
    ASSERT_EQ(u.y, rng.next_float());
  }

  Sampler far(SamplerKind::Sobol, 9, 31, 1ull << 32);
  Rng far_rng(9, 31, 1ull << 32);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(far.next_float(), far_rng.next_float());
  EXPECT_EQ(far.requests_made(), 0);
  Sampler near(SamplerKind::Sobol, 9, 31, (1ull << 32) - 1);
  near.next_2d();
  near.next_float();
  EXPECT_EQ(near.requests_made(), 2);
}

TEST(SobolSampler, NamesRoundTrip) {
  for (SamplerKind k : {SamplerKind::Sobol, SamplerKind::Independent})
    EXPECT_EQ(parse_sampler_name(sampler_name(k)), k);
  EXPECT_FALSE(parse_sampler_name("halton"));
}

class SamplerSceneTest : public TempDirTest {
 protected:
  Scene with_sampler(const std::string& element) {
    write_text(path("s.xml"),
               "<scene version=\"3.0.0\">\n<sensor type=\"perspective\"><float name=\"fov\" "
               "value=\"40\"/>\n" +
                   element + "\n</sensor>\n</scene>");
    return load_scene(path("s.xml"));
  }
};

TEST_F(SamplerSceneTest, TheScenesSamplerMaps) {
  Scene none = with_sampler("");
  EXPECT_FALSE(none.sampler);  // render then uses kDefaultSampler
  Scene independent = with_sampler(
      R"(<sampler type="independent"><integer name="sample_count" value="9"/></sampler>)");
  EXPECT_EQ(independent.sampler, SamplerKind::Independent);
  EXPECT_EQ(independent.sample_count, 9);
  EXPECT_TRUE(independent.warnings.empty());
  // sobol is ours: no warning.
  Scene sobol =
      with_sampler(R"(<sampler type="sobol"><integer name="sample_count" value="8"/></sampler>)");
  EXPECT_EQ(sobol.sampler, SamplerKind::Sobol);
  EXPECT_EQ(sobol.sample_count, 8);
  EXPECT_TRUE(sobol.warnings.empty());
  for (const char* type : {"stratified", "multijitter", "orthogonal", "ldsampler"}) {
    Scene s =
        with_sampler(fmt::format(R"(<sampler type="{}"><integer name="sample_count" value="16"/>
      <boolean name="jitter" value="true"/></sampler>)",
                                 type));
    EXPECT_EQ(s.sampler, SamplerKind::Sobol) << type;
    EXPECT_EQ(s.sample_count, 16);
    ASSERT_EQ(s.warnings.size(), 2u) << type;
    EXPECT_CONTAINS(s.warnings[0],
                    fmt::format("s.xml:3: sampler '{}' rendered with Owen-scrambled Sobol", type));
    EXPECT_CONTAINS(s.warnings[1], "s.xml:4: sampler '" + std::string(type) +
                                       "': parameter 'jitter' is not supported");
  }
  EXPECT_CONTAINS(error_of([&] { with_sampler(R"(<sampler type="magic"/>)"); }),
                  "s.xml:3: sampler 'magic' is not supported");
  // The render uses the scene's, unless told otherwise.
  RenderSettings settings;
  EXPECT_EQ(resolve_sampler(settings, none), kDefaultSampler);
  EXPECT_EQ(resolve_sampler(settings, independent), SamplerKind::Independent);
  settings.sampler = SamplerKind::Sobol;
  EXPECT_EQ(resolve_sampler(settings, independent), SamplerKind::Sobol);
}

// An analytic direct-light scene (tests/renderer/direct_lighting_test.cpp): a diffuse plane
// under a 2 x 1 rectangle light at height 1.5, seen at one point; L = rho/pi * pi Le F.
class SobolConvergenceTest : public TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    const double a = 1, b = 0.5, h = 1.5, le = 3, rho = 0.6;
    const double x = a / h, y = b / h;
    const double f_corner = (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
                             y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
                            (2 * kPi);
    exact = rho / kPi * kPi * le * 4 * f_corner;
    std::string body = R"(
  <shape type="rectangle"><transform name="toWorld"><scale value="100"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></shape>
  <shape type="rectangle"><transform name="toWorld">
      <scale x="1" y="0.5" z="1"/><rotate x="1" angle="180"/><translate z="1.5"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
    <emitter type="area"><rgb name="radiance" value="3"/></emitter></shape>)";
    write_text(path("plane.xml"), scene_xml(3, 3, "40,0,30", "0,0,0", "0,0,1", 0.01f, body, 2));
    scene = load_scene(path("plane.xml"));
  }
  // Over `runs` seeds: the RMSE of the centre pixel's mean against the exact value, and the
  // root mean square of the standard error its moment2 channel reports.
  struct Errors {
    double rmse = 0, reported = 0;
  };
  Errors errors(SamplerKind kind, int spp, int runs) {
    double squared = 0, reported = 0;
    for (int run = 0; run < runs; ++run) {
      RenderSettings settings;
      settings.spp = spp;
      settings.seed = std::uint32_t(run);
      settings.sampler = kind;
      settings.crop = Window{1, 1, 1, 1};
      ChannelStats s = channel_stats(render_scene(scene, settings).image, 0);
      squared += (s.mean - exact) * (s.mean - exact);
      reported += s.standard_error * s.standard_error;
    }
    return {std::sqrt(squared / runs), std::sqrt(reported / runs)};
  }
  double exact = 0;
  Scene scene;
};

TEST_F(SobolConvergenceTest, ThreeTimesLowerErrorAt64Samples) {
  Errors sobol = errors(SamplerKind::Sobol, 64, 200),
         independent = errors(SamplerKind::Independent, 64, 200);
  fmt::print(
      "64 spp, 200 seeds: RMSE sobol {:.3g}, independent {:.3g} (ratio {:.1f}); exact {:.5f}\n",
      sobol.rmse, independent.rmse, independent.rmse / sobol.rmse, exact);
  EXPECT_GT(independent.rmse, 3 * sobol.rmse);
}

TEST_F(SobolConvergenceTest, ReportedStandardErrorIsTrueForIndependentAndAnUpperBoundForSobol) {
  // Independent samples: the per-sample spread over sqrt(n) is the error of the mean (RMSE over
  // 200 seeds within +-25% of it: the sampling error of 200 squared errors is ~10%). Sobol
  // points: the per-sample spread is the same, but the mean's error falls faster than
  // 1/sqrt(n), so the reported value overestimates it, by a factor growing with n (measured:
  // 2.4x at 16 spp, 6.0x at 64, 10.4x at 256). Not a theorem: Owen's bound only says a scrambled
  // net's variance is at most a constant times the independent one's.
  for (int spp : {16, 64, 256}) {
    Errors independent = errors(SamplerKind::Independent, spp, 200);
    Errors sobol = errors(SamplerKind::Sobol, spp, 200);
    fmt::print(
        "{} spp: independent RMSE {:.3g} reported {:.3g}; sobol RMSE {:.3g} reported {:.3g} "
        "({:.1f}x)\n",
        spp, independent.rmse, independent.reported, sobol.rmse, sobol.reported,
        sobol.reported / sobol.rmse);
    EXPECT_NEAR(independent.rmse / independent.reported, 1.0, 0.25) << spp;
    EXPECT_GT(sobol.reported / sobol.rmse, spp >= 64 ? 3.0 : 1.0) << spp;
    // The per-sample spread itself does not depend on the sampler (same integrand).
    EXPECT_NEAR(sobol.reported / independent.reported, 1.0, 0.1) << spp;
  }
}

TEST_F(SobolConvergenceTest, MergedStandardErrorOfSobolPartsIsAnUpperBound) {
  // exrmerge's stderr.* of two merged parts [0, 128) + [128, 256), against the merged mean's
  // real error over 100 seeds: the true error for independent parts, an overestimate for Sobol
  // ones (whose merge is the 256-sample render, net structure and all).
  for (SamplerKind kind : {SamplerKind::Independent, SamplerKind::Sobol}) {
    double squared = 0, reported = 0;
    const int runs = 100;
    for (int run = 0; run < runs; ++run) {
      std::vector<MergePart> parts;
      for (std::int64_t offset : {0, 128}) {
        RenderSettings settings;
        settings.spp = 128;
        settings.sample_offset = offset;
        settings.seed = std::uint32_t(run);
        settings.sampler = kind;
        settings.crop = Window{1, 1, 1, 1};
        MergePart part;
        part.image = render_scene(scene, settings).image;
        part.header = read_part_header(fmt::format("part{}.exr", offset), part.image);
        parts.push_back(std::move(part));
      }
      const Image merged = merge_parts(parts, {}).image;
      const double error = merged.at(0, 0, merged.channel_index("R")) - exact;
      const double stderr_r = merged.at(0, 0, merged.channel_index(kStderrChannels[0]));
      squared += error * error;
      reported += stderr_r * stderr_r;
    }
    const double ratio = std::sqrt(reported / squared);
    fmt::print("{}: merged stderr / real error = {:.2f}\n", sampler_name(kind), ratio);
    if (kind == SamplerKind::Independent)
      EXPECT_NEAR(ratio, 1.0, 0.3);
    else
      EXPECT_GT(ratio, 3.0);
  }
}

}  // namespace
}  // namespace darkroom::testing
