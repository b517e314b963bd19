// The refusals of a merge, and the header reading they rest on. Each is one line naming files.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <set>

#include "common/error.h"
#include "renderer/merge/merge.h"

namespace darkroom {

namespace {

std::string describe(const Window& w) {
  return fmt::format("{}x{} at ({},{})", w.width, w.height, w.x, w.y);
}

std::set<std::string> merged_channel_set(const Image& image) {
  std::set<std::string> names;
  for (const std::string& name : image.channel_names)
    if (!is_derived_channel(name)) names.insert(name);
  return names;
}

std::string join(const std::vector<std::string>& items) {
  return fmt::format("{}", fmt::join(items, ","));
}

}  // namespace

bool is_derived_channel(const std::string& name) {
  return name == kSampleCountChannel || name.rfind("stderr.", 0) == 0;
}

PartHeader read_part_header(const std::string& name, const Image& image) {
  PartHeader header;
  header.name = name;
  // denoise keeps its input's header; its pixels are no longer a mean of samples.
  if (image.attributes.count("darkroom:denoiser"))
    fail("{}: a denoised image (darkroom:denoiser), not a partial render: its pixels are no "
         "mean of samples to merge",
         name);
  try {
    if (!load_partial_info(image.attributes, header.info)) {
      // No Darkroom attributes: a plain image, i.e. one sample of unknown index.
      header.plain = true;
      header.info.samples = 1;
      header.unranged_samples = 1;
      return header;
    }
  } catch (const UserError& e) {
    fail("{}: {}", name, e.what());
  }
  const PartialRenderInfo& info = header.info;
  if (info.samples < 0) fail("{}: darkroom:samples is negative ({})", name, info.samples);

  auto unranged = image.attributes.find(kUnrangedSamplesAttribute);
  if (unranged != image.attributes.end()) {
    const int* value = std::get_if<int>(&unranged->second);
    if (!value || *value < 0)
      fail("{}: {} is not a non-negative int", name, kUnrangedSamplesAttribute);
    header.unranged_samples = *value;
  } else if (info.ranges.empty()) {
    header.unranged_samples = info.samples;  // a writer that did not record its ranges
  }

  std::vector<SampleRange> sorted = info.ranges;
  std::sort(sorted.begin(), sorted.end(),
            [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  std::int64_t in_ranges = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (i > 0 && sorted[i].begin < sorted[i - 1].end)
      fail("{}: darkroom:sampleRanges '{}' overlaps itself", name, format_ranges(info.ranges));
    in_ranges += sorted[i].count();
  }
  // Compared as samples - unranged (both ints: no overflow); a range may hold up to 2^63 - 1
  // samples, and in_ranges + unranged overflowed (undefined behaviour) for such a header.
  if (in_ranges != info.samples - header.unranged_samples)
    fail("{}: darkroom:samples is {} but darkroom:sampleRanges '{}' hold {}{}", name, info.samples,
         format_ranges(info.ranges), in_ranges,
         header.unranged_samples ? fmt::format(" (+{} unranged)", header.unranged_samples) : "");
  return header;
}

void check_layout(const MergePart& reference, const MergePart& part) {
  const Image& a = reference.image;
  const Image& b = part.image;
  const std::string& an = reference.header.name;
  const std::string& bn = part.header.name;
  if (!(a.data_window == b.data_window))
    fail("cannot merge {} with {}: data window {} differs from {}", bn, an, describe(b.data_window),
         describe(a.data_window));
  if (!(a.display_window == b.display_window))
    fail("cannot merge {} with {}: display window {} differs from {}", bn, an,
         describe(b.display_window), describe(a.display_window));
  std::set<std::string> sa = merged_channel_set(a), sb = merged_channel_set(b);
  if (sa != sb) {
    std::vector<std::string> missing, extra;
    std::set_difference(sa.begin(), sa.end(), sb.begin(), sb.end(), std::back_inserter(missing));
    std::set_difference(sb.begin(), sb.end(), sa.begin(), sa.end(), std::back_inserter(extra));
    std::vector<std::string> what;
    if (!missing.empty()) what.push_back(fmt::format("it lacks {}", join(missing)));
    if (!extra.empty()) what.push_back(fmt::format("it has {} too", join(extra)));
    fail("cannot merge {} with {}: different channels ({})", bn, an, fmt::join(what, "; "));
  }
}

bool check_same_scene(const PartHeader& reference, const PartHeader& part, bool force) {
  // A plain EXR says nothing about its scene; the warning about it says so.
  if (reference.plain || part.plain) return false;
  const PartialRenderInfo& a = reference.info;
  const PartialRenderInfo& b = part.info;
  std::string what;
  if (a.scene_hash != b.scene_hash)
    what =
        fmt::format("scene hash {} differs from {}", b.scene_hash.empty() ? "(none)" : b.scene_hash,
                    a.scene_hash.empty() ? "(none)" : a.scene_hash);
  else if (a.max_depth != b.max_depth)
    what = fmt::format("max depth {} differs from {}", b.max_depth, a.max_depth);
  else
    return false;
  if (!force)
    fail("cannot merge {} with {}: {} (--force merges anyway)", part.name, reference.name, what);
  return true;
}

bool check_same_sampling(const PartHeader& reference, const PartHeader& part, bool force) {
  if (reference.plain || part.plain) return false;
  const PartialRenderInfo& a = reference.info;
  const PartialRenderInfo& b = part.info;
  std::string what;
  if (a.sampler != b.sampler)
    what = fmt::format("sampler {} differs from {}", b.sampler, a.sampler);
  else if (a.strategy != b.strategy)
    what = fmt::format("strategy {} differs from {}", b.strategy, a.strategy);
  else if (a.seed != b.seed)
    what = fmt::format("seed {} differs from {}", b.seed, a.seed);
  else
    return false;
  if (!force)
    fail("cannot merge {} with {}: {} (--force merges anyway)", part.name, reference.name, what);
  return true;
}

bool check_no_overlap(const std::vector<PartHeader>& earlier, const PartHeader& part,
                      bool allow_overlap) {
  bool overlap = false;
  for (const PartHeader& other : earlier) {
    for (const SampleRange& r : part.info.ranges) {
      for (const SampleRange& o : other.info.ranges) {
        SampleRange both{std::max(r.begin, o.begin), std::min(r.end, o.end)};
        if (both.count() <= 0) continue;
        if (!allow_overlap)
          fail(
              "cannot merge {} with {}: both hold samples {}-{}{} (the same samples twice would "
              "fake convergence; --allow-overlap merges anyway)",
              part.name, other.name, both.begin, both.end,
              part.info.seed != other.info.seed ? ", though with different seeds" : "");
        overlap = true;
      }
    }
  }
  return overlap;
}

std::vector<SampleRange> coalesce_ranges(std::vector<SampleRange> ranges) {
  std::sort(ranges.begin(), ranges.end(), [](const SampleRange& a, const SampleRange& b) {
    return a.begin < b.begin || (a.begin == b.begin && a.end < b.end);
  });
  std::vector<SampleRange> out;
  for (const SampleRange& r : ranges) {
    if (r.count() <= 0) continue;
    if (!out.empty() && r.begin <= out.back().end)
      out.back().end = std::max(out.back().end, r.end);
    else
      out.push_back(r);
  }
  return out;
}

std::vector<SampleRange> find_gaps(const std::vector<SampleRange>& coalesced) {
  std::vector<SampleRange> gaps;
  for (std::size_t i = 1; i < coalesced.size(); ++i)
    if (coalesced[i].begin > coalesced[i - 1].end)
      gaps.push_back({coalesced[i - 1].end, coalesced[i].begin});
  return gaps;
}

}  // namespace darkroom
