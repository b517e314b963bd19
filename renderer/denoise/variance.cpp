#include "renderer/denoise/variance.h"

#include <algorithm>
#include <vector>

namespace darkroom::denoise {

const char* variance_estimate_name(VarianceEstimate estimate) {
  switch (estimate) {
    case VarianceEstimate::Halves: return "halves";
    case VarianceEstimate::Moments: return "moments";
    case VarianceEstimate::ScaledMoments: return "scaled-moments";
  }
  return "?";
}

std::optional<VarianceEstimate> parse_variance_estimate(const std::string& name) {
  for (VarianceEstimate e : {VarianceEstimate::Halves, VarianceEstimate::Moments,
                             VarianceEstimate::ScaledMoments})
    if (name == variance_estimate_name(e)) return e;
  return std::nullopt;
}

Buffer box_sum(const Buffer& in, int radius) {
  const int w = in.width, h = in.height;
  Buffer out(w, h, in.channels);
  std::vector<double> table(std::size_t(w + 1) * (h + 1));
  for (int c = 0; c < in.channels; ++c) {
    const float* src = in.channel(c);
    std::fill(table.begin(), table.end(), 0.0);
    for (int y = 0; y < h; ++y) {
      double row = 0;
      for (int x = 0; x < w; ++x) {
        row += src[std::size_t(y) * w + x];
        table[std::size_t(y + 1) * (w + 1) + x + 1] = table[std::size_t(y) * (w + 1) + x + 1] + row;
      }
    }
    float* dst = out.channel(c);
    for (int y = 0; y < h; ++y) {
      const int y0 = std::max(y - radius, 0), y1 = std::min(y + radius + 1, h);
      for (int x = 0; x < w; ++x) {
        const int x0 = std::max(x - radius, 0), x1 = std::min(x + radius + 1, w);
        auto t = [&](int tx, int ty) { return table[std::size_t(ty) * (w + 1) + tx]; };
        dst[std::size_t(y) * w + x] = float(t(x1, y1) - t(x0, y1) - t(x1, y0) + t(x0, y0));
      }
    }
  }
  return out;
}

Buffer moment_variance(const HalfMoments& m) {
  const std::size_t n = m.mean.pixel_count();
  Buffer out(m.mean.width, m.mean.height, 3);
  const float* count = m.count.channel(0);
  for (int c = 0; c < 3; ++c) {
    const float* mean = m.mean.channel(c);
    const float* moment2 = m.moment2.channel(c);
    float* v = out.channel(c);
    for (std::size_t i = 0; i < n; ++i) {
      const double samples = count[i];
      // E[x^2] - E[x]^2 can round slightly negative; one sample says nothing of its spread.
      const double spread = std::max(0.0, double(moment2[i]) - double(mean[i]) * mean[i]);
      v[i] = samples > 1 ? float(spread / (samples - 1)) : 0.0f;
    }
  }
  return out;
}

std::array<Buffer, 2> half_variances(const HalfMoments& a, const HalfMoments& b,
                                     VarianceEstimate estimate, int box_radius) {
  const int w = a.mean.width, h = a.mean.height;
  const std::size_t n = a.mean.pixel_count();
  const float* na = a.count.channel(0);
  const float* nb = b.count.channel(0);
  // The halves' squared difference, and its share per half: var A = d^2 nB / (nA + nB).
  Buffer diff2(w, h, 3);
  for (int c = 0; c < 3; ++c) {
    const float* ma = a.mean.channel(c);
    const float* mb = b.mean.channel(c);
    float* d = diff2.channel(c);
    for (std::size_t i = 0; i < n; ++i) {
      const float diff = ma[i] - mb[i];
      d[i] = na[i] > 0 && nb[i] > 0 ? diff * diff : 0.0f;
    }
  }
  std::array<Buffer, 2> out{Buffer(w, h, 3), Buffer(w, h, 3)};
  if (estimate == VarianceEstimate::Halves) {
    for (int c = 0; c < 3; ++c)
      for (std::size_t i = 0; i < n; ++i) {
        const double total = double(na[i]) + nb[i];
        const double d = diff2.channel(c)[i];
        out[0].channel(c)[i] = total > 0 ? float(d * nb[i] / total) : 0.0f;
        out[1].channel(c)[i] = total > 0 ? float(d * na[i] / total) : 0.0f;
      }
    return out;
  }
  out[0] = moment_variance(a);
  out[1] = moment_variance(b);
  if (estimate == VarianceEstimate::Moments) return out;

  // ScaledMoments: the moments predict E[(A - B)^2] = var A + var B; the halves measure it.
  Buffer predicted(w, h, 3);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i)
      predicted.channel(c)[i] =
          na[i] > 0 && nb[i] > 0 ? out[0].channel(c)[i] + out[1].channel(c)[i] : 0.0f;
  const Buffer measured_sum = box_sum(diff2, box_radius);
  const Buffer predicted_sum = box_sum(predicted, box_radius);
  for (int c = 0; c < 3; ++c)
    for (std::size_t i = 0; i < n; ++i) {
      const float p = predicted_sum.channel(c)[i];
      const float ratio = p > 0 ? measured_sum.channel(c)[i] / p : 1.0f;
      out[0].channel(c)[i] *= ratio;
      out[1].channel(c)[i] *= ratio;
    }
  return out;
}

}  // namespace darkroom::denoise
