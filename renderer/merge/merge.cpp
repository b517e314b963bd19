// The weighted merge: sum of count * mean per pixel and channel in double, divided by the total
// count at the end. Because each part holds the mean of its samples, this is exactly the mean over
// the union of samples, and merging merged files gives the same result (up to float32 rounding).
#include "renderer/merge/merge.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

// The layout and channel order of the output: the first part without its pixels.
MergePart layout_of(const MergePart& part) {
  MergePart ref;
  ref.header = part.header;
  const Image& in = part.image;
  ref.image.width = in.width;
  ref.image.height = in.height;
  ref.image.channels = in.channels;
  ref.image.channel_names = in.channel_names;
  ref.image.data_window = in.data_window;
  ref.image.display_window = in.display_window;
  return ref;
}

// Attributes the merge computes itself; never copied from a part.
bool is_merge_attribute(const std::string& name) {
  static const char* const kNames[] = {
      "darkroom:samples",   "darkroom:sampleRanges",   "darkroom:seed",
      "darkroom:sceneHash", "darkroom:maxDepth",       "darkroom:renderSeconds",
      "darkroom:version",   kUnrangedSamplesAttribute, kInputHashesAttribute,
      "darkroom:sampler",   "darkroom:strategy"};
  return std::any_of(std::begin(kNames), std::end(kNames),
                     [&](const char* n) { return name == n; });
}

struct ErrorSums {
  std::array<double, 3> sum{};
  std::int64_t defined = 0, undefined = 0;
  static ErrorSums combine(ErrorSums a, const ErrorSums& b) {
    for (int c = 0; c < 3; ++c) a.sum[c] += b.sum[c];
    a.defined += b.defined;
    a.undefined += b.undefined;
    return a;
  }
};

}  // namespace

void MergeAccumulator::add(const MergePart& part) {
  const PartHeader& header = part.header;
  const bool first = headers_.empty();
  if (first) {
    reference_ = layout_of(part);
    shared_attributes_ = part.image.attributes;
    for (const std::string& name : part.image.channel_names)
      if (!is_derived_channel(name)) channels_.push_back(name);
    sums_.assign(part.image.pixel_count() * channels_.size(), 0.0);
    counts_.assign(part.image.pixel_count(), 0.0);
  } else {
    // Every refusal before any pixel is touched, so a refused part leaves the sums as they were.
    check_layout(reference_, part);
    for (const PartHeader& earlier : headers_) {
      if (earlier.plain) continue;
      if (check_same_scene(earlier, header, options_.force))
        report_.warnings.push_back(
            fmt::format("{}: from a different scene than {} (merged because of --force)",
                        header.name, earlier.name));
      break;  // all earlier ranged parts already agree with the first of them
    }
    if (check_no_overlap(headers_, header, options_.allow_overlap))
      report_.warnings.push_back(fmt::format(
          "{}: sample ranges overlap an earlier part (merged because of --allow-overlap)",
          header.name));
    // After the overlap check, whose message names a seed difference as the likely cause.
    for (const PartHeader& earlier : headers_) {
      if (earlier.plain) continue;
      if (check_same_sampling(earlier, header, options_.force))
        report_.warnings.push_back(
            fmt::format("{}: another sampler, strategy or seed than {} (merged because of --force)",
                        header.name, earlier.name));
      break;
    }
    std::erase_if(shared_attributes_, [&](const auto& item) {
      auto it = part.image.attributes.find(item.first);
      return it == part.image.attributes.end() || !(it->second == item.second);
    });
  }
  if (header.plain)
    report_.warnings.push_back(fmt::format(
        "{}: no Darkroom attributes; merged as one sample of unknown index", header.name));
  else if (header.unranged_samples > 0 && header.info.ranges.empty())
    report_.warnings.push_back(
        fmt::format("{}: no sample ranges; its {} samples cannot be checked for overlap",
                    header.name, header.unranged_samples));
  if (header.info.samples == 0)
    report_.warnings.push_back(fmt::format("{}: holds no sample; it adds nothing", header.name));

  PartSummary summary{header, 0};
  if (header.info.samples > 0) {
    const Image& image = part.image;
    const std::size_t nc = channels_.size();
    std::vector<int> index(nc);
    for (std::size_t c = 0; c < nc; ++c) index[c] = image.channel_index(channels_[c]);
    const int count_index = image.channel_index(kSampleCountChannel);
    const double samples = double(header.info.samples);
    const int width = image.width;
    summary.nonfinite_pixels = parallel_reduce_rows(
        image.height, std::int64_t(0),
        [&](int y0, int y1) {
          std::int64_t excluded = 0;
          for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < width; ++x) {
              const float* px = image.pixel(x, y);
              // A merged input knows how many samples each pixel really holds.
              const double weight = count_index >= 0 ? double(px[count_index]) : samples;
              bool usable = std::isfinite(weight) && weight >= 0 && weight <= samples;
              for (std::size_t c = 0; c < nc && usable; ++c) usable = std::isfinite(px[index[c]]);
              if (!usable) {
                ++excluded;
                continue;
              }
              if (weight == 0) continue;
              const std::size_t p = std::size_t(y) * width + x;
              counts_[p] += weight;
              double* sum = &sums_[p * nc];
              for (std::size_t c = 0; c < nc; ++c) sum[c] += weight * double(px[index[c]]);
            }
          }
          return excluded;
        },
        [](std::int64_t a, std::int64_t b) { return a + b; });
  }
  if (summary.nonfinite_pixels > 0) {
    report_.warnings.push_back(fmt::format(
        "{}: {} pixels hold NaN or infinity; left out of the merge at those pixels (see the {} "
        "channel)",
        header.name, summary.nonfinite_pixels, kSampleCountChannel));
    report_.nonfinite_pixels += summary.nonfinite_pixels;
  }
  headers_.push_back(header);
  report_.parts.push_back(summary);
}

MergeResult MergeAccumulator::finish() {
  if (headers_.empty()) fail("nothing to merge: no part was added");
  MergeReport& report = report_;

  // ---- Header ----
  PartialRenderInfo info;
  std::vector<SampleRange> all_ranges;
  std::vector<std::string> hashes;
  const PartHeader* first_ranged = nullptr;
  bool seeds_differ = false, samplers_differ = false, strategies_differ = false;
  bool scenes_differ = false;
  for (const PartHeader& h : headers_) {
    report.total_samples += h.info.samples;
    info.render_seconds += h.info.render_seconds;
    all_ranges.insert(all_ranges.end(), h.info.ranges.begin(), h.info.ranges.end());
    if (h.plain) continue;
    if (std::find(hashes.begin(), hashes.end(), h.info.scene_hash) == hashes.end())
      hashes.push_back(h.info.scene_hash);
    if (!first_ranged) {
      first_ranged = &h;
      continue;
    }
    seeds_differ |= h.info.seed != first_ranged->info.seed;
    samplers_differ |= h.info.sampler != first_ranged->info.sampler;
    strategies_differ |= h.info.strategy != first_ranged->info.strategy;
    scenes_differ |= h.info.scene_hash != first_ranged->info.scene_hash ||
                     h.info.max_depth != first_ranged->info.max_depth;
  }
  if (report.total_samples == 0) fail("nothing to merge: the parts hold no sample");
  if (report.total_samples > INT_MAX)
    fail("{} samples per pixel do not fit darkroom:samples (an int)", report.total_samples);
  info.samples = report.total_samples;
  report.ranges = coalesce_ranges(all_ranges);
  report.gaps = find_gaps(report.ranges);
  info.ranges = report.ranges;
  // Samples the ranges do not account for: plain inputs, and the repeats of an allowed overlap.
  std::int64_t ranged = 0;
  for (const SampleRange& r : report.ranges) ranged += r.count();
  const std::int64_t unranged = report.total_samples - ranged;
  if (first_ranged) {
    info.seed = first_ranged->info.seed;
    // As for scenes: a forced mix is no sampler, so merging it again needs --force again.
    info.sampler = samplers_differ ? "mixed" : first_ranged->info.sampler;
    info.strategy = strategies_differ ? "mixed" : first_ranged->info.strategy;
    info.max_depth = first_ranged->info.max_depth;
    // A forced mix is not any one scene: a hash no render has keeps --force needed downstream.
    info.scene_hash = scenes_differ ? fmt::format("mixed:{}", fmt::join(hashes, "+"))
                                    : first_ranged->info.scene_hash;
  }
  if (!report.gaps.empty()) {
    // A cluster task that died leaves a hole; merging over it silently would ship an image with
    // fewer samples than asked for, so it takes an explicit --allow-gaps.
    std::string list = format_ranges(report.gaps);
    if (!options_.allow_gaps)
      fail(
          "samples {} are missing between the merged ranges {}: the parts do not cover one range "
          "(render the missing samples, or --allow-gaps to merge anyway)",
          list, format_ranges(report.ranges));
    report.warnings.push_back(fmt::format("samples {} are missing between the merged ranges {}",
                                          list, format_ranges(report.ranges)));
  }
  if (seeds_differ)
    report.warnings.push_back(
        fmt::format("the parts were rendered with different seeds; the header keeps {}'s seed {}",
                    first_ranged->name, info.seed));

  // ---- Channels ----
  const std::size_t nc = channels_.size();
  auto find = [&](const std::string& name) {
    auto it = std::find(channels_.begin(), channels_.end(), name);
    return it == channels_.end() ? -1 : int(it - channels_.begin());
  };
  std::array<int, 3> mean_index{find("R"), find("G"), find("B")};
  std::array<int, 3> moment_index{find(kMoment2Channels[0]), find(kMoment2Channels[1]),
                                  find(kMoment2Channels[2])};
  bool has_moments = true;
  for (int c = 0; c < 3; ++c) has_moments &= mean_index[c] >= 0 && moment_index[c] >= 0;
  report.has_stderr = has_moments && report.total_samples > 1;
  if (has_moments && !report.has_stderr)
    report.warnings.push_back("one sample in all: no standard error can be estimated");
  const double total = double(report.total_samples);
  const bool per_pixel_counts =
      std::any_of(counts_.begin(), counts_.end(), [&](double n) { return n != total; });

  std::vector<std::string> names = channels_;
  if (report.has_stderr)
    names.insert(names.end(), std::begin(kStderrChannels), std::end(kStderrChannels));
  if (per_pixel_counts) names.push_back(kSampleCountChannel);
  Image out(reference_.image.width, reference_.image.height, names);
  out.data_window = reference_.image.data_window;
  out.display_window = reference_.image.display_window;
  const int stderr_base = int(nc);
  const int count_channel = per_pixel_counts ? out.channels - 1 : -1;

  // ---- Pixels ----
  const int width = out.width;
  std::int64_t empty_pixels = 0;
  ErrorSums errors = parallel_reduce_rows(
      out.height, ErrorSums{},
      [&](int y0, int y1) {
        ErrorSums acc;
        for (int y = y0; y < y1; ++y) {
          for (int x = 0; x < width; ++x) {
            const std::size_t p = std::size_t(y) * width + x;
            const double n = counts_[p];
            float* px = out.pixel(x, y);
            if (count_channel >= 0) px[count_channel] = float(n);
            if (n == 0) {
              ++acc.undefined;  // counted again below as an empty pixel; values stay 0
              continue;
            }
            const double* sum = &sums_[p * nc];
            for (std::size_t c = 0; c < nc; ++c) px[c] = float(sum[c] / n);
            if (!report.has_stderr) continue;
            if (n < 2) {
              for (int c = 0; c < 3; ++c)
                px[stderr_base + c] = std::numeric_limits<float>::infinity();
              ++acc.undefined;
              continue;
            }
            for (int c = 0; c < 3; ++c) {
              const double mean = sum[mean_index[c]] / n;
              const double moment2 = sum[moment_index[c]] / n;
              // E[x²] − E[x]² can come out slightly negative from rounding in the parts.
              const double variance = std::max(0.0, moment2 - mean * mean);
              const double error = std::sqrt(variance / (n - 1));  // Bessel-corrected, over sqrt(n)
              px[stderr_base + c] = float(error);
              acc.sum[c] += error;
            }
            ++acc.defined;
          }
        }
        return acc;
      },
      ErrorSums::combine);
  empty_pixels = std::count(counts_.begin(), counts_.end(), 0.0);
  report.pixels_without_samples = empty_pixels;
  if (report.has_stderr) {
    report.pixels_without_stderr = errors.undefined;
    for (int c = 0; c < 3; ++c)
      report.mean_stderr[c] = errors.defined ? errors.sum[c] / double(errors.defined) : 0.0;
  }
  if (empty_pixels > 0)
    report.warnings.push_back(
        fmt::format("{} pixels have no finite value in any part; written as 0 with {} 0",
                    empty_pixels, kSampleCountChannel));

  // What every part agrees on travels on (e.g. a camera or crop note); the merge's own fields
  // are written fresh, so a merged input's stale ones cannot leak through.
  out.attributes = shared_attributes_;
  std::erase_if(out.attributes, [](const auto& item) { return is_merge_attribute(item.first); });
  store_partial_info(info, out.attributes);
  if (unranged > 0) out.attributes[kUnrangedSamplesAttribute] = int(unranged);
  if (!hashes.empty())
    out.attributes[kInputHashesAttribute] = fmt::format("{}", fmt::join(hashes, ","));
  return {std::move(out), report};
}

MergeResult merge_parts(const std::vector<MergePart>& parts, const MergeOptions& options) {
  MergeAccumulator accumulator(options);
  for (const MergePart& part : parts) accumulator.add(part);
  return accumulator.finish();
}

}  // namespace darkroom
