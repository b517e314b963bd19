#include "renderer/denoise/denoise.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/error.h"
#include "common/version.h"
#include "renderer/denoise/outliers.h"

namespace darkroom::denoise {

namespace {

struct FeatureSet {
  const char* name;
  const char* channels[3];
  float scale;  // to unit range
};
constexpr FeatureSet kFeatureSets[] = {
    {"albedo", {"albedo.R", "albedo.G", "albedo.B"}, 1.0f},
    {"normal", {"normal.X", "normal.Y", "normal.Z"}, 0.5f},
};

struct Layout {
  int colour[3] = {-1, -1, -1};
  int moment2[3] = {-1, -1, -1};
  int count = -1;
  std::vector<int> features;
  std::vector<float> scales;
};

Layout layout_of(const Image& image, const DenoiseParams& params, DenoiseReport* report) {
  Layout l;
  for (int c = 0; c < 3; ++c) {
    l.colour[c] = image.channel_index(std::string(1, "RGB"[c]));
    l.moment2[c] = image.channel_index(kMoment2Channels[c]);
  }
  l.count = image.channel_index(kSampleCountChannel);
  for (const std::string& wanted : params.features) {
    const FeatureSet* set = nullptr;
    for (const FeatureSet& s : kFeatureSets)
      if (wanted == s.name) set = &s;
    if (!set) fail("--features {}: '{}' is not albedo or normal", fmt::join(params.features, ","),
                   wanted);
    int idx[3];
    bool present = true;
    for (int c = 0; c < 3; ++c) present &= (idx[c] = image.channel_index(set->channels[c])) >= 0;
    if (report) (present ? report->features_used : report->features_missing).push_back(wanted);
    if (!present) continue;
    for (int c = 0; c < 3; ++c) {
      l.features.push_back(idx[c]);
      l.scales.push_back(set->scale);
    }
  }
  return l;
}

bool has_moments(const Layout& l) {
  return l.moment2[0] >= 0 && l.moment2[1] >= 0 && l.moment2[2] >= 0;
}

Buffer planes(const Image& image, const std::vector<int>& channels,
              const std::vector<float>& scales = {}) {
  Buffer out(image.width, image.height, int(channels.size()));
  const std::size_t n = image.pixel_count();
  for (std::size_t c = 0; c < channels.size(); ++c) {
    float* dst = out.channel(int(c));
    const float scale = scales.empty() ? 1.0f : scales[c];
    for (std::size_t i = 0; i < n; ++i)
      dst[i] = image.pixels[i * image.channels + channels[c]] * scale;
  }
  return out;
}

Buffer counts(const Image& image, const Layout& l, std::int64_t samples) {
  Buffer out(image.width, image.height, 1, float(samples));
  if (l.count >= 0) out = planes(image, {l.count});
  return out;
}

// One half, as the algorithm takes it, and what the glue keeps beside it.
struct HalfPlanes {
  Buffer colour, moment2, count, features, usable;
  double share = 0;
};

HalfPlanes half_planes(const Half& half, const Layout& l, double share, DenoiseReport& report) {
  HalfPlanes h;
  h.colour = planes(half.image, {l.colour[0], l.colour[1], l.colour[2]});
  if (has_moments(l)) h.moment2 = planes(half.image, {l.moment2[0], l.moment2[1], l.moment2[2]});
  h.count = counts(half.image, l, half.samples);
  h.features = planes(half.image, l.features, l.scales);
  h.share = share;
  h.usable = Buffer(half.image.width, half.image.height, 1, 1.0f);
  for (std::size_t i = 0; i < h.colour.pixel_count(); ++i) {
    bool ok = h.count.channel(0)[i] > 0;
    if (!ok) ++report.empty_pixels;
    bool sane = true;
    for (int c = 0; c < 3; ++c) sane &= std::isfinite(h.colour.channel(c)[i]) && h.colour.channel(c)[i] >= 0;
    if (ok && !sane) ++report.negative_pixels;
    h.usable.channel(0)[i] = ok && sane ? 1.0f : 0.0f;
  }
  return h;
}

// The albedo the colour is divided by (albedo.R/G/B of the merged image, at least
// kAlbedoFloor: emitters and the background have none), or an empty buffer.
Buffer albedo_divisor(const Image& merged, const DenoiseParams& params) {
  const int r = merged.channel_index("albedo.R"), g = merged.channel_index("albedo.G"),
            b = merged.channel_index("albedo.B");
  if (!params.demodulate || r < 0 || g < 0 || b < 0) return {};
  Buffer d = planes(merged, {r, g, b});
  for (float& v : d.values) v = std::isfinite(v) ? std::max(v, kAlbedoFloor) : 1.0f;
  return d;
}

// colour / d and moment2 / d^2 (moment2 may be empty), in place.
void demodulate(const Buffer& d, Buffer& colour, Buffer* moment2) {
  for (std::size_t i = 0; i < colour.values.size(); ++i) {
    colour.values[i] /= d.values[i];
    if (moment2 && !moment2->values.empty()) moment2->values[i] /= d.values[i] * d.values[i];
  }
}

// Each replaced pixel's variance: the mean of its 8 neighbours' that are usable and kept.
Buffer neighbours_variance(const Buffer& variance, const Buffer& replaced, const Buffer& usable) {
  Buffer out = variance;
  const int w = variance.width, h = variance.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = std::size_t(y) * w + x;
      if (replaced.channel(0)[p] == 0) continue;
      double sums[3] = {0, 0, 0};
      int count = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int qx = x + dx, qy = y + dy;
          if (qx < 0 || qy < 0 || qx >= w || qy >= h) continue;
          const std::size_t q = std::size_t(qy) * w + qx;
          if (q == p || replaced.channel(0)[q] != 0 || usable.channel(0)[q] == 0) continue;
          for (int c = 0; c < 3; ++c) sums[c] += variance.channel(c)[q];
          ++count;
        }
      if (count > 0)
        for (int c = 0; c < 3; ++c) out.channel(c)[p] = float(sums[c] / count);
    }
  return out;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// A first-order fit can undershoot next to a bright edge: radiance below 0 is set to 0, counted.
void clamp_negative(Buffer& colour, const Buffer& usable, DenoiseReport& report) {
  const std::size_t n = colour.pixel_count();
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i) {
      float& v = colour.channel(c)[i];
      if (usable.channel(0)[i] != 0 && v < 0) {
        v = 0;
        ++report.clamped_values;
      }
    }
}

Image output_image(const Image& merged, const Buffer& colour, const DenoiseParams& params,
                   const DenoiseReport& report) {
  Image out(merged.width, merged.height, {"R", "G", "B"});
  out.data_window = merged.data_window;
  out.display_window = merged.display_window;
  out.attributes = merged.attributes;
  for (std::size_t i = 0; i < out.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c) out.pixels[i * 3 + c] = colour.channel(c)[i];
  out.attributes[kDenoiserAttribute] = fmt::format(
      "NFOR (Bitterli et al. 2016), Darkroom denoise {}", kVersion);
  out.attributes[kDenoiseParamsAttribute] = describe_params(params, report);
  return out;
}

DenoiseOutput denoise_single(const DenoiseInput& input, const DenoiseParams& params,
                             const ProgressFn& progress) {
  DenoiseOutput result;
  DenoiseReport& report = result.report;
  const Image& merged = input.merged.image;
  const PartHeader& first = input.merged.report.parts.front().header;
  const Layout l = layout_of(merged, params, &report);
  if (!has_moments(l) || input.merged.report.total_samples < 2)
    fail(
        "{}: one image without moment2.R/G/B channels (or of one sample): denoise needs two or "
        "more parts of one render, which it splits into two halves, or one merged render with "
        "its moment2 channels",
        first.name);
  // Under sobol the moments overstate the mean's error (2.4x at 16 spp, 6x at 64, 10x at 256
  // on an analytic scene: docs/render.md); weights built on them would blur what they see as
  // noise. Only the halves measure that error.
  const std::string& sampler = input.merged.report.parts.front().header.info.sampler;
  if (!first.plain && sampler != "independent")
    fail(
        "{}: one {} render: its moment2 channels overstate its noise (stratified samples), so "
        "denoise needs the parts it was merged from (two or more: their halves show the noise), "
        "or a render with --sampler independent",
        first.name, sampler);
  HalfPlanes h;
  h.colour = planes(merged, {l.colour[0], l.colour[1], l.colour[2]});
  h.moment2 = planes(merged, {l.moment2[0], l.moment2[1], l.moment2[2]});
  h.count = counts(merged, l, input.merged.report.total_samples);
  const Buffer divisor = albedo_divisor(merged, params);
  if (!divisor.values.empty()) demodulate(divisor, h.colour, &h.moment2);
  const Buffer variance = moment_variance({h.colour, h.moment2, h.count});
  const Buffer features = planes(merged, l.features, l.scales);
  Buffer usable(merged.width, merged.height, 1, 1.0f);
  for (std::size_t i = 0; i < usable.pixel_count(); ++i) {
    bool ok = h.count.channel(0)[i] > 0;
    for (int c = 0; c < 3; ++c) ok &= std::isfinite(h.colour.channel(c)[i]) && h.colour.channel(c)[i] >= 0;
    if (!ok) ++report.unusable_pixels;
    usable.channel(0)[i] = ok ? 1.0f : 0.0f;
  }
  report.nonfinite_pixels = input.merged.report.nonfinite_pixels;
  NforResult r = nfor_single(h.colour, variance, features, usable, params.nfor, progress);
  report.times = r.times;
  if (!divisor.values.empty())
    for (std::size_t i = 0; i < r.colour.values.size(); ++i) r.colour.values[i] *= divisor.values[i];
  report.demodulated = !divisor.values.empty();
  clamp_negative(r.colour, usable, report);
  result.image = output_image(merged, r.colour, params, report);
  return result;
}

}  // namespace

std::string describe_params(const DenoiseParams& params, const DenoiseReport& report) {
  const NforParams& p = params.nfor;
  const std::string features = report.features_used.empty()
                                   ? "none"
                                   : fmt::format("{}", fmt::join(report.features_used, ","));
  return fmt::format(
      "window {}, patch {}, bandwidths {}, ridge {}, features {}, variance {}, demodulated {}, "
      "raw candidate {}, error scale {}, second pass {}, raw bound {}, {}",
      p.regression.window_radius, p.regression.patch_radius,
      fmt::join(p.regression.bandwidths, ","), p.regression.ridge, features,
      report.halves ? variance_estimate_name(params.variance) : "moments (one image)",
      report.demodulated ? "yes" : "no", p.raw_candidate ? "on" : "off",
      p.scaled_errors ? fmt::format("floor {}", p.error_scale.floor) : std::string("off"),
      p.second_pass ? "on" : "off", p.raw_bound.sigmas, p.exact ? "exact" : "fast");
}

DenoiseOutput denoise(const DenoiseInput& input, const DenoiseParams& params,
                      const ProgressFn& progress) {
  if (!input.halves) return denoise_single(input, params, progress);
  const auto start = std::chrono::steady_clock::now();
  DenoiseOutput result;
  DenoiseReport& report = result.report;
  report.halves = true;
  report.nonfinite_pixels = input.merged.report.nonfinite_pixels;
  const Image& merged = input.merged.image;
  const Half& ha = (*input.halves)[0];
  const Half& hb = (*input.halves)[1];
  const Layout l = layout_of(merged, params, &report);
  const std::string& sampler = input.merged.report.parts.front().header.info.sampler;
  if (params.variance != VarianceEstimate::Halves && !has_moments(l))
    fail("--variance {}: the parts have no moment2.R/G/B channels (use --variance halves)",
         variance_estimate_name(params.variance));
  // Measured against converged references (docs/denoise.md#the-noise-estimate): under sobol
  // the moments predict 1.2-3.7x the mean's squared error, the contiguous halves 1.1-1.5x.
  if (params.variance == VarianceEstimate::Moments && sampler != "independent")
    fail("--variance moments: the parts are {} renders, whose moment2 channels overstate their "
         "noise (stratified samples); use halves or scaled-moments",
         sampler);
  const double total = double(ha.samples + hb.samples);
  HalfPlanes a = half_planes(ha, layout_of(ha.image, params, nullptr), double(ha.samples) / total,
                             report);
  HalfPlanes b = half_planes(hb, layout_of(hb.image, params, nullptr), double(hb.samples) / total,
                             report);
  const Buffer divisor = albedo_divisor(merged, params);
  report.demodulated = !divisor.values.empty();
  if (report.demodulated) {
    demodulate(divisor, a.colour, &a.moment2);
    demodulate(divisor, b.colour, &b.moment2);
  }
  std::array<Buffer, 2> var = half_variances({a.colour, a.moment2, a.count},
                                             {b.colour, b.moment2, b.count}, params.variance);

  // Outliers and unusable pixels take the other half's value; what they held beyond it (none
  // for a pixel without samples) is put back at that pixel after filtering. The variance of
  // both halves there (which the outlier inflated, in either estimate) is its neighbours'.
  const std::size_t n = a.colour.pixel_count();
  Buffer both(merged.width, merged.height, 1);
  for (std::size_t i = 0; i < n; ++i)
    both.channel(0)[i] = a.usable.channel(0)[i] * b.usable.channel(0)[i];
  const Buffer out_a = find_outliers(a.colour, var[0], b.colour, var[1], both);
  const Buffer out_b = find_outliers(b.colour, var[1], a.colour, var[0], both);
  Buffer excess(merged.width, merged.height, 3);
  Buffer usable(merged.width, merged.height, 1, 1.0f);
  Buffer replaced(merged.width, merged.height, 1);
  for (std::size_t i = 0; i < n; ++i) {
    const bool ua = a.usable.channel(0)[i] != 0, ub = b.usable.channel(0)[i] != 0;
    HalfPlanes* x = nullptr;
    const HalfPlanes* y = nullptr;
    if (!ua && !ub) {
      usable.channel(0)[i] = 0.0f;
      ++report.unusable_pixels;
      continue;
    } else if (!ua || out_a.channel(0)[i] != 0) {
      report.outliers += ua;
      x = &a, y = &b;
    } else if (!ub || out_b.channel(0)[i] != 0) {
      report.outliers += ub;
      x = &b, y = &a;
    } else {
      continue;
    }
    const bool held_samples = x->count.channel(0)[i] > 0;
    for (int c = 0; c < 3; ++c) {
      if (held_samples)
        excess.channel(c)[i] +=
            float(x->share) * (x->colour.channel(c)[i] - y->colour.channel(c)[i]);
      x->colour.channel(c)[i] = y->colour.channel(c)[i];
    }
    for (int c = 0; c < x->features.channels; ++c)
      x->features.channel(c)[i] = y->features.channel(c)[i];
    replaced.channel(0)[i] = 1.0f;
  }
  for (Buffer& v : var) v = neighbours_variance(v, replaced, usable);
  report.times.push_back({"input and variance", seconds_since(start)});

  HalfData da{std::move(a.colour), std::move(var[0]), std::move(a.features), a.share};
  HalfData db{std::move(b.colour), std::move(var[1]), std::move(b.features), b.share};
  NforResult r = nfor_halves(da, db, usable, params.nfor, progress);
  report.times.insert(report.times.end(), r.times.begin(), r.times.end());
  report.chosen = r.chosen;
  report.bounded_values = std::int64_t(r.bounded);
  const Buffer raw = planes(merged, {l.colour[0], l.colour[1], l.colour[2]});
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i)
      r.colour.channel(c)[i] =
          usable.channel(0)[i] != 0
              ? (r.colour.channel(c)[i] + excess.channel(c)[i]) *
                    (report.demodulated ? divisor.channel(c)[i] : 1.0f)
              : raw.channel(c)[i];
  clamp_negative(r.colour, usable, report);
  result.image = output_image(merged, r.colour, params, report);
  return result;
}

}  // namespace darkroom::denoise
