#include "renderer/denoise/nfor.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "common/parallel.h"
#include "renderer/denoise/variance.h"

namespace darkroom::denoise {

namespace {

using Clock = std::chrono::steady_clock;

struct Stages {
  NforResult& result;
  const ProgressFn& progress;
  double done = 0, total = 1;
  Clock::time_point start = Clock::now();
  // Closes the stage running since the last call; `weight` is its share of the work.
  void next(const char* name, double weight) {
    const auto now = Clock::now();
    result.times.push_back({name, std::chrono::duration<double>(now - start).count()});
    start = now;
    done += weight;
    if (progress) progress(std::min(done / total, 1.0));
  }
};

// The per-pixel operations of the pipeline, over all channels.
template <typename Fn>
Buffer map(int w, int h, int channels, Fn&& fn) {
  Buffer out(w, h, channels);
  const std::size_t n = out.pixel_count();
  parallel_for_rows(channels, [&](int c0, int c1) {
    for (int c = c0; c < c1; ++c)
      for (std::size_t i = 0; i < n; ++i) out.channel(c)[i] = fn(c, i);
  }, 1);
  return out;
}

std::vector<Buffer> filter(const NforParams& p, const std::vector<const Buffer*>& images,
                           const Buffer& guide, const Buffer& variance, const NlMeansParams& np,
                           const Buffer& usable) {
  return p.exact ? nl_means_exact(images, guide, variance, np, &usable)
                 : nl_means(images, guide, variance, np, &usable);
}

std::vector<Buffer> regress(const NforParams& p, const RegressionInput& in,
                            const RegressionParams& rp) {
  return p.exact ? collaborative_regression_exact(in, rp) : collaborative_regression(in, rp);
}

// Feature variance of each half from the halves' difference (no feature moments are rendered),
// summed over 3 x 3 so that one pixel's chance agreement does not claim a noiseless edge.
std::array<Buffer, 2> feature_variances(const HalfData& a, const HalfData& b) {
  const int w = a.features.width, h = a.features.height;
  const Buffer d2 = map(w, h, a.features.channels, [&](int c, std::size_t i) {
    const float d = a.features.channel(c)[i] - b.features.channel(c)[i];
    return d * d / 9.0f;
  });
  const Buffer smooth = box_sum(d2, 1);
  return {map(w, h, smooth.channels,
              [&](int c, std::size_t i) { return float(smooth.channel(c)[i] * b.share); }),
          map(w, h, smooth.channels,
              [&](int c, std::size_t i) { return float(smooth.channel(c)[i] * a.share); })};
}

// Each pixel's variance as the bound takes it: the larger of its own and the median of the
// variances over the (2r + 1)^2 box around it, over the median's expected share of the mean
// (kChiSquareMedian): one degree of freedom per pixel, so a pixel whose halves agree by chance
// does not claim to be noiseless, and a spike next door does not make its neighbours look noisy.
constexpr float kChiSquareMedian = 0.4549f;  // median of chi-square with 1 degree of freedom
// A pixel's least data weight in 5.4: never 0, so that a window of pixels all kept raw still
// has a fit (whose prediction their blend then ignores).
constexpr float kMinDataWeight = 1e-4f;

// `with_own`: the larger of that and the pixel's own; else the box's median alone.
Buffer robust_variance(const Buffer& variance, const Buffer& usable, int r, bool with_own = true) {
  const int w = variance.width, h = variance.height;
  Buffer out(w, h, variance.channels);
  parallel_for_rows(h, [&](int y0, int y1) {
    std::vector<float> box(std::size_t(2 * r + 1) * (2 * r + 1));
    for (int y = y0; y < y1; ++y)
      for (int c = 0; c < variance.channels; ++c)
        for (int x = 0; x < w; ++x) {
          const std::size_t i = std::size_t(y) * w + x;
          int count = 0;
          for (int v = std::max(y - r, 0); v <= std::min(y + r, h - 1); ++v)
            for (int u = std::max(x - r, 0); u <= std::min(x + r, w - 1); ++u)
              if (usable.channel(0)[std::size_t(v) * w + u] != 0)
                box[count++] = variance.channel(c)[std::size_t(v) * w + u];
          if (count == 0) continue;
          std::nth_element(box.begin(), box.begin() + count / 2, box.begin() + count);
          const float median = box[count / 2] / kChiSquareMedian;
          out.channel(c)[i] = with_own ? std::max(median, variance.channel(c)[i]) : median;
        }
  });
  return out;
}

// The output held within `sigmas` robust standard errors of the raw merged pixel (RawBound).
// `median`: robust_variance(raw_variance, usable, bound.radius, false) if already computed (the
// bound takes the larger of it and the pixel's own), or null.
std::size_t bound_by_raw(Buffer& out, const Buffer& raw, const Buffer& raw_variance,
                         const Buffer& usable, const RawBound& bound,
                         const Buffer* median = nullptr) {
  if (bound.sigmas <= 0) return 0;
  Buffer variance;
  if (median) {
    variance = *median;
    for (std::size_t i = 0; i < variance.values.size(); ++i)
      variance.values[i] = std::max(variance.values[i], raw_variance.values[i]);
  } else {
    variance = robust_variance(raw_variance, usable, bound.radius);
  }
  const float sigmas = bound.sigmas;
  std::size_t bounded = 0;
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < raw.pixel_count(); ++i) {
      if (usable.channel(0)[i] == 0) continue;
      const float slack = sigmas * std::sqrt(variance.channel(c)[i]);
      const float r = raw.channel(c)[i];
      float& o = out.channel(c)[i];
      const float held = std::clamp(o, r - slack, r + slack);
      bounded += held != o;
      o = held;
    }
  return bounded;
}

}  // namespace

NforResult nfor_halves(const HalfData& a, const HalfData& b, const Buffer& usable,
                       const NforParams& params, const ProgressFn& progress) {
  NforResult result;
  const int w = a.colour.width, h = a.colour.height;
  const float sa = float(a.share), sb = float(b.share);
  Stages stages{result, progress};
  stages.total = 1 + 4 + 2 + (params.second_pass ? 2.5 : 0);

  // 5.1: each half's features, weighted by the other half's.
  Buffer fa = a.features, fb = b.features;
  if (a.features.channels > 0) {
    const std::array<Buffer, 2> fvar = feature_variances(a, b);
    fa = std::move(filter(params, {&a.features}, b.features, fvar[1], params.feature_filter,
                          usable)[0]);
    fb = std::move(filter(params, {&b.features}, a.features, fvar[0], params.feature_filter,
                          usable)[0]);
  }
  stages.next("feature prefilter", 1);

  // 5.2: A fitted on B's features, weighted by B's colour; B likewise.
  std::vector<Buffer> filtered_a =
      regress(params, {a.colour, b.colour, b.variance, fb, &usable}, params.regression);
  std::vector<Buffer> filtered_b =
      regress(params, {b.colour, a.colour, a.variance, fa, &usable}, params.regression);
  stages.next("regression", 4);

  // 5.3: candidates and their errors. A's result is held against B, which it was never fitted
  // to: E[(B - F_A)^2] = MSE(F_A) + var B. For the output s_A F_A + s_B F_B:
  //   MSE = s_A MSE(F_A) + s_B MSE(F_B) - s_A s_B E[(F_A - F_B)^2].
  std::vector<const Buffer*> cand_a, cand_b;
  if (params.raw_candidate) {
    cand_a.push_back(&a.colour);
    cand_b.push_back(&b.colour);
  }
  for (std::size_t k = 0; k < filtered_a.size(); ++k) {
    cand_a.push_back(&filtered_a[k]);
    cand_b.push_back(&filtered_b[k]);
  }
  const Buffer raw = map(w, h, 3, [&](int c, std::size_t i) {
    return sa * a.colour.channel(c)[i] + sb * b.colour.channel(c)[i];
  });
  const Buffer raw_variance = map(w, h, 3, [&](int c, std::size_t i) {
    return sa * sa * a.variance.channel(c)[i] + sb * sb * b.variance.channel(c)[i];
  });
  std::vector<Buffer> errors;
  for (std::size_t k = 0; k < cand_a.size(); ++k) {
    const bool is_raw = params.raw_candidate && k == 0;
    errors.push_back(map(w, h, 3, [&](int c, std::size_t i) {
      if (is_raw) return raw_variance.channel(c)[i];
      const float fa_ = cand_a[k]->channel(c)[i], fb_ = cand_b[k]->channel(c)[i];
      const float ea = fa_ - b.colour.channel(c)[i], eb = fb_ - a.colour.channel(c)[i];
      const float mse_a = ea * ea - b.variance.channel(c)[i];
      const float mse_b = eb * eb - a.variance.channel(c)[i];
      return sa * mse_a + sb * mse_b - sa * sb * (fa_ - fb_) * (fa_ - fb_);
    }));
  }
  // Each pixel's errors in units of its own error scale (ErrorScale, nfor.h): the choice at a
  // pixel compares sums of its neighbours' errors, so only their ratio to one another matters.
  // The box medians, shared with the bound when its box is the same.
  Buffer median;
  if (params.scaled_errors)
    median = robust_variance(raw_variance, usable, params.error_scale.radius, false);
  const Buffer* bound_median =
      params.scaled_errors && params.raw_bound.radius == params.error_scale.radius ? &median
                                                                                   : nullptr;
  if (params.scaled_errors) {
    const Buffer& scale = median;
    const float floor = params.error_scale.floor;
    for (std::size_t i = 0; i < scale.values.size(); ++i) {
      const float x = raw.values[i];
      const float s = std::max({scale.values[i], floor * (x * x + 0.01f), 1e-30f});
      for (Buffer& e : errors) e.values[i] /= s;
    }
  }
  std::vector<const Buffer*> error_ptrs;
  for (const Buffer& e : errors) error_ptrs.push_back(&e);
  const std::vector<Buffer> smooth_errors =
      filter(params, error_ptrs, raw, raw_variance, params.error_filter, usable);
  // One-hot choice of the least error, smoothed by the same filter into blending weights.
  std::vector<Buffer> choices(cand_a.size(), Buffer(w, h, 3));
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < raw.pixel_count(); ++i) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < smooth_errors.size(); ++k)
        if (smooth_errors[k].channel(c)[i] < smooth_errors[best].channel(c)[i]) best = k;
      choices[best].channel(c)[i] = 1.0f;
    }
  std::vector<const Buffer*> choice_ptrs;
  for (const Buffer& s : choices) choice_ptrs.push_back(&s);
  const std::vector<Buffer> weights =
      filter(params, choice_ptrs, raw, raw_variance, params.error_filter, usable);
  auto blend = [&](const std::vector<const Buffer*>& cands) {
    return map(w, h, 3, [&](int c, std::size_t i) {
      float sum = 0, weight_sum = 0;
      for (std::size_t k = 0; k < cands.size(); ++k) {
        sum += weights[k].channel(c)[i] * cands[k]->channel(c)[i];
        weight_sum += weights[k].channel(c)[i];
      }
      return sum / weight_sum;
    });
  };
  const Buffer result_a = blend(cand_a), result_b = blend(cand_b);
  for (const Buffer& wk : weights) {
    double sum = 0;
    for (float v : wk.values) sum += v;
    result.chosen.push_back(sum / double(wk.values.size()));
  }
  stages.next("error estimate and selection", 2);

  if (!params.second_pass) {
    result.colour = map(w, h, 3, [&](int c, std::size_t i) {
      return sa * result_a.channel(c)[i] + sb * result_b.channel(c)[i];
    });
    result.bounded =
        bound_by_raw(result.colour, raw, raw_variance, usable, params.raw_bound, bound_median);
    return result;
  }
  // 5.4: merged features and result, each with the variance its halves' difference shows.
  Buffer features = fa;
  if (fa.channels > 0) {
    const Buffer merged = map(w, h, fa.channels, [&](int c, std::size_t i) {
      return sa * fa.channel(c)[i] + sb * fb.channel(c)[i];
    });
    const Buffer merged_variance = map(w, h, fa.channels, [&](int c, std::size_t i) {
      const float d = fa.channel(c)[i] - fb.channel(c)[i];
      return sa * sb * d * d;
    });
    features = std::move(filter(params, {&merged}, merged, merged_variance,
                                params.final_feature_filter, usable)[0]);
  }
  const Buffer merged = map(w, h, 3, [&](int c, std::size_t i) {
    return sa * result_a.channel(c)[i] + sb * result_b.channel(c)[i];
  });
  const Buffer merged_variance = map(w, h, 3, [&](int c, std::size_t i) {
    const float d = result_a.channel(c)[i] - result_b.channel(c)[i];
    return sa * sb * d * d;
  });
  // The raw candidate's share of each pixel (the largest over its channels): where 5.3 kept the
  // raw pixel, no fit beat its noise, and 5.4 must not blur it after all. Such a pixel counts
  // as data in 5.4 only by the rest of its share (its halves' difference, huge at a highlight
  // found by one sample, would make it resemble every neighbourhood), and its output is the
  // blend of 5.3's value and 5.4's by that share.
  Buffer kept(w, h, 1), data_weight(w, h, 1, 1.0f);
  if (params.raw_candidate)
    for (std::size_t i = 0; i < kept.pixel_count(); ++i) {
      float share = 0;
      for (int c = 0; c < 3; ++c) {
        float sum = 0;
        for (const Buffer& wk : weights) sum += wk.channel(c)[i];
        if (sum > 0) share = std::max(share, weights[0].channel(c)[i] / sum);
      }
      kept.channel(0)[i] = share;
      data_weight.channel(0)[i] = std::max(1.0f - share, kMinDataWeight);
    }
  RegressionParams final_params = params.regression;
  final_params.bandwidths = {params.final_bandwidth};
  RegressionInput final_input{merged, merged, merged_variance, features, &usable};
  final_input.data_weight = &data_weight;
  result.colour = std::move(regress(params, final_input, final_params)[0]);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < kept.pixel_count(); ++i) {
      const float k = kept.channel(0)[i];
      float& o = result.colour.channel(c)[i];
      o = k * merged.channel(c)[i] + (1 - k) * o;
    }
  result.bounded =
      bound_by_raw(result.colour, raw, raw_variance, usable, params.raw_bound, bound_median);
  stages.next("second pass", 2.5);
  return result;
}

NforResult nfor_single(const Buffer& colour, const Buffer& variance, const Buffer& features,
                       const Buffer& usable, const NforParams& params,
                       const ProgressFn& progress) {
  NforResult result;
  Stages stages{result, progress};
  RegressionParams final_params = params.regression;
  final_params.bandwidths = {params.final_bandwidth};
  result.colour =
      std::move(regress(params, {colour, colour, variance, features, &usable}, final_params)[0]);
  stages.next("regression", 1);
  return result;
}

}  // namespace darkroom::denoise
