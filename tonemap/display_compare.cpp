#include "tonemap/display_compare.h"

#include <cmath>
#include <cstdlib>
#include <vector>

#include "common/error.h"
#include "tonemap/display_encoding.h"
#include "tonemap/gaussian_blur.h"

namespace darkroom {

DisplayDifference compare_display(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    fail("cannot compare a {}x{} image with a {}x{} one", a.width, a.height, b.width, b.height);
  if (a.channels < 3 || b.channels < 3) fail("cannot compare images without R, G and B");
  DisplayDifference result;
  const std::size_t n = a.pixel_count();
  if (n == 0) return result;
  constexpr double kSigma = 1.5;
  constexpr double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
  GaussianBlurSettings exact;
  exact.method = GaussianMethod::direct;
  double sum_codes = 0, sum_ssim = 0;
  std::vector<float> x(n), y(n), xx(n), yy(n), xy(n);
  for (int c = 0; c < 3; ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      const int ca = quantize_8bit(a.pixels[i * a.channels + c]);
      const int cb = quantize_8bit(b.pixels[i * b.channels + c]);
      const int d = std::abs(ca - cb);
      sum_codes += d;
      result.max_codes = std::max(result.max_codes, d);
      x[i] = float(ca);
      y[i] = float(cb);
      xx[i] = float(ca * ca);
      yy[i] = float(cb * cb);
      xy[i] = float(ca * cb);
    }
    // Local means and (co)variances: Gaussian-weighted moments (eqs. 14-16 with weights w).
    auto blur = [&](const std::vector<float>& plane) {
      return gaussian_blur(plane, a.width, a.height, kSigma, exact);
    };
    const auto mx = blur(x), my = blur(y), mxx = blur(xx), myy = blur(yy), mxy = blur(xy);
    for (std::size_t i = 0; i < n; ++i) {
      const double ux = mx[i], uy = my[i];
      const double vx = std::max(0.0, double(mxx[i]) - ux * ux);
      const double vy = std::max(0.0, double(myy[i]) - uy * uy);
      const double cxy = double(mxy[i]) - ux * uy;
      sum_ssim += ((2 * ux * uy + c1) * (2 * cxy + c2)) / ((ux * ux + uy * uy + c1) * (vx + vy + c2));
    }
  }
  result.mean_codes = sum_codes / double(3 * n);
  result.ssim = sum_ssim / double(3 * n);
  return result;
}

}  // namespace darkroom
