#include "renderer/denoise/denoise_input.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "common/error.h"

namespace darkroom::denoise {

namespace {

std::int64_t first_sample(const PartHeader& h) {
  std::int64_t first = INT64_MAX;
  for (const SampleRange& r : h.info.ranges) first = std::min(first, r.begin);
  return first;  // INT64_MAX for parts without ranges: they sort last, in input order
}

// A half merged with exrmerge's code. Its parts passed the whole merge's checks already; gaps
// inside a half are the whole merge's business (--allow-gaps), not the half's.
Half merge_half(std::vector<MergePart>& parts, const std::vector<int>& side, int which,
                const InputOptions& options) {
  MergeOptions merge = options.merge;
  merge.allow_gaps = true;
  MergeAccumulator accumulator(merge);
  Half half;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (side[i] != which) continue;
    accumulator.add(parts[i]);
    half.parts.push_back(parts[i].header.name);
    parts[i].image = Image();  // each part belongs to one half: drop its pixels now
  }
  MergeResult result = accumulator.finish();
  half.samples = result.report.total_samples;
  half.ranges = result.report.ranges;
  half.image = std::move(result.image);
  return half;
}

}  // namespace

std::vector<int> split_into_halves(const std::vector<PartHeader>& headers, bool* by_seed) {
  const std::size_t n = headers.size();
  if (by_seed) *by_seed = false;
  if (n < 2) return {};
  std::vector<int> side(n, 0);
  std::set<std::uint32_t> seeds;
  for (const PartHeader& h : headers)
    if (!h.plain) seeds.insert(h.info.seed);
  const bool all_ranged = std::none_of(headers.begin(), headers.end(),
                                       [](const PartHeader& h) { return h.plain; });
  std::int64_t total = 0;
  for (const PartHeader& h : headers) total += h.info.samples;
  if (seeds.size() == 2 && all_ranged) {
    // Two renders of different seeds: each seed's samples are one half.
    for (std::size_t i = 0; i < n; ++i) side[i] = headers[i].info.seed == *seeds.begin() ? 0 : 1;
    if (by_seed) *by_seed = true;
  } else {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return first_sample(headers[a]) < first_sample(headers[b]);
    });
    // The prefix whose samples come closest to half (the earlier split on a tie).
    std::int64_t best_gap = INT64_MAX, prefix = 0;
    std::size_t best = 0;
    for (std::size_t k = 0; k + 1 < n; ++k) {
      prefix += headers[order[k]].info.samples;
      const std::int64_t gap = std::abs(2 * prefix - total);
      if (gap < best_gap) {
        best_gap = gap;
        best = k + 1;
      }
    }
    for (std::size_t k = best; k < n; ++k) side[order[k]] = 1;
  }
  std::int64_t in_first = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (side[i] == 0) in_first += headers[i].info.samples;
  if (in_first == 0 || in_first == total) return {};
  return side;
}

namespace {

DenoiseInput split(std::vector<MergePart> parts, MergeAccumulator& whole,
                   const InputOptions& options,
                   const std::function<void(const std::string&)>& warn) {
  DenoiseInput input;
  input.merged = whole.finish();
  for (const std::string& line : input.merged.report.warnings) warn(line);
  if (parts.size() == 1) return input;
  std::vector<PartHeader> headers;
  for (const MergePart& part : parts) headers.push_back(part.header);
  const std::vector<int> side = split_into_halves(headers, &input.split_by_seed);
  if (side.empty())
    fail("cannot split {} parts into two halves that both hold samples (one part holds them all)",
         parts.size());
  input.halves = std::array<Half, 2>{merge_half(parts, side, 0, options),
                                     merge_half(parts, side, 1, options)};
  return input;
}

}  // namespace

DenoiseInput prepare_denoise_input(std::vector<MergePart> parts, const InputOptions& options,
                                   const std::function<void(const std::string&)>& warn) {
  if (parts.empty()) fail("nothing to denoise: no part was given");
  MergeAccumulator whole(options.merge);
  for (const MergePart& part : parts) whole.add(part);
  return split(std::move(parts), whole, options, warn);
}

DenoiseInput load_denoise_input(const std::vector<std::string>& paths, const InputOptions& options,
                                const std::function<void(const std::string&)>& warn) {
  // The whole merge runs as the parts are read, with exrmerge's loop and its refusals on the
  // way; the parts stay in memory until each half is merged.
  MergeAccumulator whole(options.merge);
  std::vector<MergePart> parts;
  add_part_files(whole, paths, options.on_bad_part, warn,
                 [&](MergePart&& part) { parts.push_back(std::move(part)); });
  return split(std::move(parts), whole, options, warn);
}

}  // namespace darkroom::denoise
