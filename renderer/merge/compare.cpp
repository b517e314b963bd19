// The z-test of compare.h, pixel channel by pixel channel.
#include "renderer/merge/compare.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace darkroom {

namespace {

using Triple = std::array<double, 3>;

std::array<int, 3> rgb_channels(const MergePart& part) {
  std::array<int, 3> index{part.image.channel_index("R"), part.image.channel_index("G"),
                           part.image.channel_index("B")};
  for (int i : index)
    if (i < 0) fail("{}: no R, G, B channels to compare", part.header.name);
  return index;
}

void check_same_window(const MergePart& a, const MergePart& b) {
  const Image& x = a.image;
  const Image& y = b.image;
  if (!(x.data_window == y.data_window) || x.width != y.width || x.height != y.height)
    fail("cannot compare {} with {}: data window {}x{} at ({},{}) differs from {}x{} at ({},{})",
         a.header.name, b.header.name, x.data_window.width, x.data_window.height,
         x.data_window.x, x.data_window.y, y.data_window.width, y.data_window.height,
         y.data_window.x, y.data_window.y);
}

// Mitsuba's srgb_to_xyz (include/mitsuba/core/spectrum.h): Rec. 709 primaries, D65 white.
Triple rgb_to_xyz(const Triple& c) {
  return {0.412453 * c[0] + 0.357580 * c[1] + 0.180423 * c[2],
          0.212671 * c[0] + 0.715160 * c[1] + 0.072169 * c[2],
          0.019334 * c[0] + 0.119193 * c[1] + 0.950227 * c[2]};
}

Triple read_triple(const Image& image, int x, int y, const std::array<int, 3>& channels) {
  return {double(image.at(x, y, channels[0])), double(image.at(x, y, channels[1])),
          double(image.at(x, y, channels[2]))};
}

// Non-finite first, then by decreasing z.
bool worse(const PixelComparison& a, const PixelComparison& b) {
  const bool fa = std::isfinite(a.z), fb = std::isfinite(b.z);
  if (fa != fb) return !fa;
  return a.z > b.z;
}

}  // namespace

CompareResult compare_to_reference(const MergePart& ours, const MergePart& reference,
                                   const CompareParams& params, double ours_samples,
                                   const MergePart* reference_variance) {
  const Image& a = ours.image;
  const Image& r = reference.image;
  check_same_window(ours, reference);
  if (reference_variance) check_same_window(ours, *reference_variance);
  if (!(params.alpha > 0 && params.alpha < 1)) fail("--alpha {}: must be in (0, 1)", params.alpha);
  if (!(params.pass_fraction >= 0 && params.pass_fraction <= 1))
    fail("--pass-fraction {}: must be in [0, 1]", params.pass_fraction);
  if (!(params.variance_floor > 0)) fail("--variance-floor {}: must be > 0", params.variance_floor);

  CompareResult result;
  result.ours_samples = ours_samples > 0 ? ours_samples : double(ours.header.info.samples);
  if (ours.header.plain && !(ours_samples > 0))
    fail("{}: a plain EXR without darkroom:samples; give its sample count (--spp)",
         ours.header.name);
  if (!(result.ours_samples > 0)) fail("{}: holds no sample", ours.header.name);
  const bool reference_noise = params.reference_noise && !reference_variance;
  if (!reference_variance) {
    result.reference_samples = double(reference.header.info.samples);
    if (reference.header.plain || result.reference_samples < 2)
      fail("{}: the reference needs darkroom:samples >= 2 and moment2 channels (a render of "
           "ours), or a variance image",
           reference.header.name);
  }

  const std::array<int, 3> ours_rgb = rgb_channels(ours), ref_rgb = rgb_channels(reference);
  std::array<int, 3> variance_rgb{}, ref_m2{};
  if (reference_variance) {
    variance_rgb = rgb_channels(*reference_variance);
  } else {
    for (int c = 0; c < 3; ++c) {
      ref_m2[c] = r.channel_index(kMoment2Channels[c]);
      if (ref_m2[c] < 0)
        fail("{}: no {} channel: the reference's variance is unknown", reference.header.name,
             kMoment2Channels[c]);
    }
  }
  // Merged files with excluded samples carry per-pixel counts.
  const int ours_count = ours_samples > 0 ? -1 : a.channel_index(kSampleCountChannel);
  const int ref_count = reference_variance ? -1 : r.channel_index(kSampleCountChannel);

  const double pixels = double(a.width) * double(a.height);
  // Sidak: the per-test level at which `pixels` independent tests all pass with 1 - alpha.
  // -expm1(log1p(-alpha) / N) keeps its digits for large N, where 1 - (1 - alpha)^(1/N) loses them.
  result.corrected_alpha = -std::expm1(std::log1p(-params.alpha) / pixels);

  std::vector<PixelComparison> all;
  all.reserve(std::size_t(pixels) * 3);
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const double n = ours_count >= 0 ? double(a.at(x, y, ours_count)) : result.ours_samples;
      const double m = ref_count >= 0 ? double(r.at(x, y, ref_count)) : result.reference_samples;
      Triple mine = read_triple(a, x, y, ours_rgb), theirs = read_triple(r, x, y, ref_rgb);
      Triple variance;
      if (reference_variance) {
        variance = read_triple(reference_variance->image, x, y, variance_rgb);
      } else {
        const Triple m2 = read_triple(r, x, y, ref_m2);
        for (int c = 0; c < 3; ++c)
          variance[c] = std::max(0.0, m2[c] - theirs[c] * theirs[c]) * m / (m - 1);
      }
      if (params.xyz) {
        mine = rgb_to_xyz(mine);
        theirs = rgb_to_xyz(theirs);
        variance = rgb_to_xyz(variance);
      }
      const bool counts_valid = n > 0 && (reference_variance || m >= 2);
      for (int c = 0; c < 3; ++c) {
        PixelComparison pc;
        pc.x = x;
        pc.y = y;
        pc.channel = c;
        pc.ours = mine[c];
        pc.reference = theirs[c];
        ++result.channels;
        if (!std::isfinite(pc.ours) || !std::isfinite(pc.reference) ||
            !std::isfinite(variance[c]) || !counts_valid) {
          ++result.non_finite;
          pc.z = std::numeric_limits<double>::infinity();
          pc.p = 0;
          all.push_back(pc);
          continue;
        }
        result.ours_sum += pc.ours;
        result.reference_sum += pc.reference;
        double v = variance[c];
        if (!(v >= params.variance_floor)) {
          v = params.variance_floor;
          ++result.floored;
        }
        const double spread2 = v / n + (reference_noise ? v / m : 0.0);
        result.difference_variance += spread2;
        const double spread = std::sqrt(spread2);
        pc.z = std::fabs(pc.ours - pc.reference) / spread;
        pc.p = std::erfc(pc.z / std::sqrt(2.0));
        if (pc.p > result.corrected_alpha) ++result.passing;
        all.push_back(pc);
      }
    }
  result.passed = result.channels > 0 && result.passing_fraction() >= params.pass_fraction;
  const std::size_t keep = std::min(all.size(), std::size_t(std::max(0, params.worst_count)));
  std::partial_sort(all.begin(), all.begin() + std::ptrdiff_t(keep), all.end(), worse);
  result.worst.assign(all.begin(), all.begin() + std::ptrdiff_t(keep));
  return result;
}

}  // namespace darkroom
