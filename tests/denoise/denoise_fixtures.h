// Synthetic partial renders of a known image: every sample is drawn from (seed, pixel, sample
// index), so parts of any ranges are parts of one render, the truth is known exactly, and the
// noise is Monte Carlo-like (each sample the truth times an exponential variate of mean 1: a
// per-sample spread equal to the mean, as a diffusely lit surface at low sample counts has).
//
// A "scene" gives per pixel and sub-pixel position u in [0, 1)^2 the true colour, albedo and
// normal there; a sample takes the values at its own u, so a pixel crossed by an edge is a
// mixture, as in a render.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/partial_render.h"
#include "renderer/merge/merge.h"

namespace darkroom::testing {

struct Surface {
  std::array<float, 3> colour{};  // the expected sample value there
  std::array<float, 3> albedo{};
  std::array<float, 3> normal{0, 0, 1};
};

// (pixel x + u, pixel y + v) in pixels -> what a sample sees.
using SyntheticScene = std::function<Surface(double x, double y)>;

struct SyntheticRender {
  SyntheticScene scene;
  int width = 48, height = 48;
  std::uint32_t seed = 7;
  bool noise = true;      // false: every sample is the expected colour
  bool aovs = true;       // albedo.* and normal.* channels
  std::string sampler = "independent";

  // Samples [begin, end) of every pixel as render writes them (means and moment2.*).
  Image part(std::int64_t begin, std::int64_t end) const {
    std::vector<std::string> names{"R", "G", "B", "moment2.R", "moment2.G", "moment2.B"};
    if (aovs)
      names.insert(names.end(),
                   {"albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y", "normal.Z"});
    Image image(width, height, names);
    const double inv = 1.0 / double(end - begin);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        std::array<double, 12> sums{};
        for (std::int64_t j = begin; j < end; ++j) {
          std::uint64_t state = hash(x, y, j);
          const double u = uniform(state), v = uniform(state);
          const Surface s = scene(x + u, y + v);
          const double factor = noise ? -std::log(1.0 - uniform(state)) : 1.0;
          for (int c = 0; c < 3; ++c) {
            const double value = s.colour[c] * factor;
            sums[c] += value;
            sums[3 + c] += value * value;
            sums[6 + c] += s.albedo[c];
            sums[9 + c] += s.normal[c];
          }
        }
        float* px = image.pixel(x, y);
        for (int c = 0; c < (aovs ? 12 : 6); ++c) px[c] = float(sums[c] * inv);
      }
    PartialRenderInfo info;
    info.samples = end - begin;
    info.ranges = {SampleRange{begin, end}};
    info.seed = seed;
    info.sampler = sampler;
    info.scene_hash = "5ca1ab1e";
    info.max_depth = 5;
    info.render_seconds = 1;
    store_partial_info(info, image.attributes);
    return image;
  }

  // The expected colour of every pixel (its mean over the pixel's area, 16 x 16 points).
  Image truth() const {
    Image image(width, height, {"R", "G", "B"});
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        for (int i = 0; i < 16; ++i)
          for (int k = 0; k < 16; ++k) {
            const Surface s = scene(x + (i + 0.5) / 16, y + (k + 0.5) / 16);
            for (int c = 0; c < 3; ++c) image.at(x, y, c) += s.colour[c] / 256.0f;
          }
    return image;
  }

  std::vector<MergePart> parts(std::int64_t samples, int count) const {
    std::vector<MergePart> out;
    for (int i = 0; i < count; ++i) {
      const std::int64_t begin = samples * i / count, end = samples * (i + 1) / count;
      MergePart part;
      part.image = this->part(begin, end);
      part.header = read_part_header("part" + std::to_string(i) + ".exr", part.image);
      out.push_back(std::move(part));
    }
    return out;
  }

 private:
  // splitmix64 (Steele, Lea and Flood 2014): a cheap stream per sample.
  static double uniform(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  std::uint64_t hash(int x, int y, std::int64_t j) const {
    std::uint64_t h = (std::uint64_t(seed) << 40) ^ (std::uint64_t(y) << 20) ^ std::uint64_t(x);
    h ^= std::uint64_t(j) * 0x9e3779b97f4a7c15ull;
    h ^= h >> 31;
    h *= 0xbf58476d1ce4e5b9ull;
    return h ^ (h >> 29);
  }
};

// A flat lit wall: one colour, one albedo, one normal.
inline SyntheticScene flat_wall(float level = 0.5f) {
  return [level](double, double) {
    return Surface{{level, level, level}, {0.7f, 0.7f, 0.7f}, {0, 0, 1}};
  };
}

// A checkerboard texture of `square` pixels under even light: colour = albedo * light.
inline SyntheticScene checkerboard(int square = 8, float dark = 0.1f, float bright = 0.8f,
                                   float light = 1.0f) {
  return [=](double x, double y) {
    const bool odd = (int(std::floor(x / square)) + int(std::floor(y / square))) % 2 != 0;
    const float a = odd ? bright : dark;
    return Surface{{a * light, a * light, a * light}, {a, a, a}, {0, 0, 1}};
  };
}

}  // namespace darkroom::testing
