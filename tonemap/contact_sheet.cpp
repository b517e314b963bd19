// The contact sheet. See contact_sheet.h.
#include "tonemap/contact_sheet.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "common/parallel.h"
#include "tonemap/luminance.h"
#include "tonemap/percentiles.h"
#include "tonemap/text_render.h"

namespace darkroom {

namespace {

constexpr float kBackground = 0.12f, kPanel = 0.18f, kBars = 0.75f;
constexpr TextColour kText{0.92f, 0.92f, 0.92f}, kDim{0.65f, 0.65f, 0.65f};

// For each output index along one axis, the input indices it covers (count[o] of them from
// first[o]) and their weights (the covered length over the output pixel's length), stored from
// offset[o] in `weights`.
struct Taps {
  std::vector<int> first, count, offset;
  std::vector<float> weights;
};
Taps area_taps(int in, int out) {
  Taps taps;
  const double scale = double(in) / out;
  for (int o = 0; o < out; ++o) {
    const double lo = o * scale, hi = (o + 1) * scale;
    const int first = int(std::floor(lo)), last = std::min(in - 1, int(std::ceil(hi)) - 1);
    taps.first.push_back(first);
    taps.count.push_back(last - first + 1);
    taps.offset.push_back(int(taps.weights.size()));
    for (int i = first; i <= last; ++i)
      taps.weights.push_back(float((std::min(hi, i + 1.0) - std::max(lo, double(i))) / scale));
  }
  return taps;
}

void fill(Image& image, int x0, int y0, int w, int h, float value) {
  for (int y = std::max(0, y0); y < std::min(image.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(image.width, x0 + w); ++x) std::fill_n(image.pixel(x, y), 3, value);
}

void paste(Image& sheet, const Image& tile, int x0, int y0) {
  for (int y = 0; y < tile.height; ++y)
    for (int x = 0; x < tile.width; ++x) std::copy_n(tile.pixel(x, y), 3, sheet.pixel(x0 + x, y0 + y));
}

std::string format_seconds(double s) { return s < 1 ? fmt::format("{:.0f} ms", s * 1e3) : fmt::format("{:.2f} s", s); }

// The histogram panel: bars of log2 luminance over the panel's width, an axis in stops, the range.
void draw_histogram(Image& sheet, const SheetInput& input, int x0, int y0, int w, int h, const TextRenderer& text,
                    const TextRenderer& bold) {
  fill(sheet, x0, y0, w, h, kPanel);
  const int axis = y0 + h - text.line_height() - 4, title = y0 + 8, top = title + 2 * text.line_height() + 4;
  const std::size_t most = input.histogram.empty() ? 0 : *std::max_element(input.histogram.begin(), input.histogram.end());
  const int bins = int(input.histogram.size());
  for (int b = 0; b < bins && most > 0; ++b) {
    const int bx0 = x0 + b * w / bins, bx1 = x0 + (b + 1) * w / bins;
    const int bar = int(std::lround(double(axis - top) * double(input.histogram[b]) / double(most)));
    fill(sheet, bx0, axis - bar, std::max(1, bx1 - bx0 - 1), bar, kBars);
  }
  if (bins > 0) {  // ticks and labels every few stops, at log2 luminance multiples of the step
    const double span = bins * input.bin_stops;
    const double step = span > 40 ? 8 : span > 20 ? 4 : 2;
    for (double stop = std::ceil(input.first_stop / step) * step; stop <= input.first_stop + span; stop += step) {
      const int x = x0 + int(std::lround((stop - input.first_stop) / span * w));
      fill(sheet, x, axis, 1, 4, kText.r);
      const std::string label = fmt::format("{:+.0f}", stop);
      text.draw(sheet, std::clamp(x - text.width(label) / 2, x0, x0 + w - text.width(label)), axis + 4, label, kDim);
    }
  }
  bold.draw(sheet, x0 + 8, title, "input luminance (log2, Rec.709)", kText);
  text.draw(sheet, x0 + 8, title + text.line_height(), fmt::format("dynamic range {:.1f} stops", input.dynamic_range_stops()), kText);
}

}  // namespace

double SheetInput::dynamic_range_stops() const {
  return min_positive > 0 && max > min_positive ? std::log2(max / min_positive) : 0.0;
}

SheetInput describe_input(const Image& hdr, std::string name, int bins) {
  SheetInput input;
  input.name = std::move(name);
  input.width = hdr.width, input.height = hdr.height;
  const std::vector<float> lum = luminance(hdr, kRec709Weights);
  const LuminanceStats stats = luminance_stats(lum);
  input.min_positive = stats.min_positive, input.max = stats.max;
  input.black = stats.zero + stats.negative;
  if (!(input.min_positive > 0)) return input;
  const std::array<double, 2> ps{0.1, 99.9};
  const std::vector<double> robust = percentiles(lum, ps, PercentileOf::positive);
  input.robust_low = robust[0], input.robust_high = robust[1];
  input.first_stop = std::floor(std::log2(input.min_positive));
  const double last_stop = std::max(input.first_stop + 1, std::ceil(std::log2(input.max)));
  input.bin_stops = (last_stop - input.first_stop) / bins;
  input.histogram.assign(std::size_t(bins), 0);
  for (float v : lum)
    if (v > 0 && std::isfinite(v)) {
      const int b = int((std::log2(double(v)) - input.first_stop) / input.bin_stops);
      ++input.histogram[std::size_t(std::clamp(b, 0, bins - 1))];
    }
  return input;
}

Image resample_area(const Image& image, int width, int height) {
  const Taps across = area_taps(image.width, width), down = area_taps(image.height, height);
  Image rows = Image::rgb(width, image.height), out = Image::rgb(width, height);
  parallel_for_rows(image.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        float* dst = rows.pixel(x, y);
        for (int k = 0; k < across.count[x]; ++k) {
          const float w = across.weights[across.offset[x] + k];
          const float* src = image.pixel(across.first[x] + k, y);
          for (int c = 0; c < 3; ++c) dst[c] += w * src[c];
        }
      }
  });
  parallel_for_rows(height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y)
      for (int k = 0; k < down.count[y]; ++k) {
        const float w = down.weights[down.offset[y] + k];
        for (int x = 0; x < width; ++x) {
          const float* src = rows.pixel(x, down.first[y] + k);
          float* dst = out.pixel(x, y);
          for (int c = 0; c < 3; ++c) dst[c] += w * src[c];
        }
      }
  });
  return out;
}

Image contact_sheet(const SheetInput& input, const std::vector<SheetPanel>& panels, const SheetLayout& layout) {
  const TextRenderer text("DejaVu Sans", layout.font_pixels), bold("DejaVu Sans:bold", layout.font_pixels);
  const int tile_w = layout.tile_width, m = layout.margin;
  const int tile_h = std::max(1, int(std::lround(double(tile_w) * input.height / std::max(1, input.width))));
  const int label_h = 2 * text.line_height() + 8, cell_h = tile_h + label_h;
  const int cells = int(panels.size()) + 1, columns = std::min(layout.columns, cells);
  const int rows = (cells + columns - 1) / columns, header = text.line_height() * 2 + m;
  Image sheet = Image::rgb(m + columns * (tile_w + m), header + rows * (cell_h + m) + m);
  fill(sheet, 0, 0, sheet.width, sheet.height, kBackground);

  bold.draw(sheet, m, m, fmt::format("{}  {}x{}", input.name, input.width, input.height), kText);
  std::string range = fmt::format("dynamic range {:.1f} stops (luminance {:.3g} to {:.4g})", input.dynamic_range_stops(),
                                  input.min_positive, input.max);
  if (input.robust_low > 0)
    range += fmt::format(", {:.1f} stops from the 0.1st to the 99.9th percentile", std::log2(input.robust_high / input.robust_low));
  if (input.black > 0) range += fmt::format(", {} black pixels", input.black);
  text.draw(sheet, m, m + text.line_height(), range, kDim);

  auto cell_origin = [&](int index) {
    return std::array<int, 2>{m + (index % columns) * (tile_w + m), header + (index / columns) * (cell_h + m)};
  };
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const SheetPanel& panel = panels[i];
    const auto [x0, y0] = cell_origin(int(i));
    paste(sheet, resample_area(panel.picture, tile_w, tile_h), x0, y0);
    const int pen = bold.draw(sheet, x0, y0 + tile_h + 4, panel.name, kText);
    text.draw(sheet, pen + 8, y0 + tile_h + 4, format_seconds(panel.seconds), kDim);
    const std::string score = panel.score ? fmt::format("TMQI Q {:.3f}  S {:.3f}  N {:.3f}", panel.score->q, panel.score->s,
                                                        panel.score->n)
                                          : std::string("TMQI: input too small (161 px needed)");
    text.draw(sheet, x0, y0 + tile_h + 4 + text.line_height(), score, kText);
  }
  const auto [hx, hy] = cell_origin(int(panels.size()));
  draw_histogram(sheet, input, hx, hy, tile_w, cell_h, text, bold);
  return sheet;
}

}  // namespace darkroom
