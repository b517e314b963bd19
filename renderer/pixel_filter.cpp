#include "renderer/pixel_filter.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace darkroom {

namespace {

// Bins of the sampling table per pixel of radius. The density is piecewise linear between |f| at
// the bins' ends, so f / p departs from a constant only by f's curvature within a bin (h^2 f'' / 8f,
// under 3e-4 for these filters at 256 per pixel): a positive filter weighs every sample alike, and
// a smooth region of the picture stays as noise-free as with Mitsuba's splatting.
constexpr int kBinsPerPixel = 256;

float mitchell(float x, float b, float c) {
  // Mitchell and Netravali 1988, "Reconstruction Filters in Computer Graphics", eq. 8.
  x = std::fabs(x);
  const float x2 = x * x, x3 = x2 * x;
  if (x < 1) return ((12 - 9 * b - 6 * c) * x3 + (-18 + 12 * b + 6 * c) * x2 + (6 - 2 * b)) / 6;
  if (x < 2)
    return ((-b - 6 * c) * x3 + (6 * b + 30 * c) * x2 + (-12 * b - 48 * c) * x + (8 * b + 24 * c)) /
           6;
  return 0;
}

int bin_count(const PixelFilter& f) { return std::max(1, int(std::ceil(f.radius * kBinsPerPixel))) * 2; }

// Sample one axis: the offset in [-radius, radius] and its density. Within bin i the density
// runs linearly from ends[2i] to ends[2i + 1]; t inverts its cumulative mass in closed form.
float sample_axis(const PixelFilter& f, float u, float& pdf) {
  const int n = int(f.cdf.size());
  const float target = u * f.cdf.back();
  const int i = std::min(int(std::upper_bound(f.cdf.begin(), f.cdf.end(), target) - f.cdf.begin()), n - 1);
  const float lo = i == 0 ? 0 : f.cdf[i - 1], hi = f.cdf[i];
  const float m = hi > lo ? std::clamp((target - lo) / (hi - lo), 0.0f, 1.0f) : 0.5f;
  const float v0 = f.ends[std::size_t(2 * i)], v1 = f.ends[std::size_t(2 * i + 1)];
  // m = (v0 t + (v1 - v0) t^2 / 2) / ((v0 + v1) / 2), solved without cancellation.
  const float root = std::sqrt(std::max(0.0f, (1 - m) * v0 * v0 + m * v1 * v1));
  const float t = v0 + root > 0 ? std::clamp(m * (v0 + v1) / (v0 + root), 0.0f, 1.0f) : m;
  const float width = 2 * f.radius / float(n);
  pdf = (v0 + (v1 - v0) * t) / f.cdf.back();
  return -f.radius + (float(i) + t) * width;
}

}  // namespace

float eval_filter(const PixelFilter& f, float x) {
  switch (f.type) {
    case PixelFilter::Type::Box:
      return std::fabs(x) <= f.radius ? 1.0f : 0.0f;
    case PixelFilter::Type::Tent:
      return std::max(0.0f, 1 - std::fabs(x) / f.radius);
    case PixelFilter::Type::Gaussian: {
      // Mitsuba's windowed Gaussian: shifted down to reach 0 at the radius.
      const float alpha = -1 / (2 * f.stddev * f.stddev);
      return std::max(0.0f, std::exp(alpha * x * x) - std::exp(alpha * f.radius * f.radius));
    }
    case PixelFilter::Type::Mitchell:
    case PixelFilter::Type::CatmullRom:
      return mitchell(x, f.b, f.c);
    case PixelFilter::Type::Lanczos: {
      x = std::fabs(x);
      if (x < 1e-6f) return 1;
      if (x > f.radius) return 0;
      const float a = kPi * x, b = a / f.radius;
      return std::sin(a) * std::sin(b) / (a * b);
    }
  }
  return 0;
}

PixelFilter make_pixel_filter(PixelFilter f) {
  if (f.type == PixelFilter::Type::Gaussian) f.radius = 4 * f.stddev;
  if (f.type == PixelFilter::Type::Mitchell || f.type == PixelFilter::Type::CatmullRom)
    f.radius = 2;
  if (f.type == PixelFilter::Type::CatmullRom) {
    f.b = 0;
    f.c = 0.5f;
  }
  assert(f.radius > 0);
  const int n = bin_count(f);
  const double width = 2.0 * f.radius / n;
  f.cdf.assign(std::size_t(n), 0);
  f.ends.assign(std::size_t(2 * n), 0);
  double sum = 0, integral = 0;
  for (int i = 0; i < n; ++i) {
    const float a = float(-f.radius + i * width), b = float(-f.radius + (i + 1) * width);
    float v0 = std::fabs(eval_filter(f, a)), v1 = std::fabs(eval_filter(f, b));
    // A bin whose ends are zeros of f but not its inside (never for these filters' spacing)
    // keeps a flat density, so that p > 0 wherever f is not 0.
    if (v0 + v1 == 0) v0 = v1 = std::fabs(eval_filter(f, 0.5f * (a + b)));
    f.ends[std::size_t(2 * i)] = v0;
    f.ends[std::size_t(2 * i + 1)] = v1;
    sum += 0.5 * (double(v0) + v1) * width;
    f.cdf[std::size_t(i)] = float(sum);
    // The integral of f by Simpson's rule on 8 sub-intervals of the bin.
    double bin = 0;
    for (int k = 0; k <= 8; ++k) {
      const double w = k == 0 || k == 8 ? 1 : k % 2 ? 4 : 2;
      bin += w * eval_filter(f, float(a + (b - a) * k / 8.0));
    }
    integral += bin * (b - a) / 24;
  }
  f.bin_mass_total = float(sum);
  f.integral = float(integral);
  return f;
}

FilterSample sample_filter(const PixelFilter& f, const V2f& u) {
  FilterSample s;
  float pdf_x = 0, pdf_y = 0;
  s.offset = V2f(sample_axis(f, u.x, pdf_x), sample_axis(f, u.y, pdf_y));
  const float pdf = pdf_x * pdf_y;
  s.weight = pdf > 0 ? eval_filter(f, s.offset.x) * eval_filter(f, s.offset.y) /
                           (pdf * f.integral * f.integral)
                     : 0;
  return s;
}

}  // namespace darkroom
