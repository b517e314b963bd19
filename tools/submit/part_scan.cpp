// Checking a plan folder's parts (part_scan.h).
#include "tools/submit/part_scan.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "renderer/merge/merge.h"

namespace darkroom::submit {
namespace fs = std::filesystem;

namespace {

// Empty when `part` holds a usable sample range for this plan; else why not.
std::string check_part(const std::string& file, const Plan& plan, const std::string& scene_hash,
                       SampleRange named, SampleRange& held) {
  PartHeader header;
  try {
    header = load_part(file).header;
  } catch (const std::exception& e) {
    return e.what();  // unreadable or truncated: names the file
  }
  const PartialRenderInfo& info = header.info;
  if (header.plain) return "no Darkroom partial-render header";
  if (info.scene_hash != scene_hash)
    return fmt::format("scene hash {} is not the scene's {} (scene or -D values changed)",
                       info.scene_hash, scene_hash);
  if (info.seed != plan.seed)
    return fmt::format("seed {} is not the plan's {}", info.seed, plan.seed);
  if (info.ranges.size() != 1)
    return fmt::format("holds ranges {}, not one", format_ranges(info.ranges));
  held = info.ranges.front();
  if (held.begin != named.begin || held.end > named.end || held.count() < 1)
    return fmt::format("holds samples {}, not a start of its name's range {}-{}",
                       format_ranges(info.ranges), named.begin, named.end);
  return {};
}

}  // namespace

std::vector<SampleRange> Coverage::todo() const {
  std::vector<SampleRange> all = resume;
  all.insert(all.end(), missing.begin(), missing.end());
  std::sort(all.begin(), all.end(),
            [](const SampleRange& a, const SampleRange& b) { return a.begin < b.begin; });
  return all;
}

std::int64_t Coverage::done_samples() const {
  std::int64_t n = 0;
  for (const ScannedPart& p : valid) n += p.held.count();
  return n;
}

Coverage scan_parts(const std::string& dir, const Plan& plan, const std::string& scene_hash) {
  std::vector<ScannedPart> found;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    ScannedPart part;
    if (!entry.is_regular_file() ||
        !parse_part_file_name(entry.path().filename().string(), part.named))
      continue;
    part.file = entry.path().string();
    part.has_state = fs::exists(part.file + ".state");
    part.why_invalid = check_part(part.file, plan, scene_hash, part.named, part.held);
    if (part.why_invalid.empty() && part.named.end > plan.total)
      part.why_invalid = fmt::format("range {}-{} reaches past the plan's {} samples",
                                     part.named.begin, part.named.end, plan.total);
    found.push_back(part);
  }
  std::sort(found.begin(), found.end(), [](const ScannedPart& a, const ScannedPart& b) {
    return a.named.begin != b.named.begin ? a.named.begin < b.named.begin
                                          : a.named.end < b.named.end;
  });

  Coverage coverage;
  std::int64_t covered_until = 0;  // valid parts are taken in order of their start
  for (ScannedPart& part : found) {
    if (!part.why_invalid.empty()) {
      coverage.invalid.push_back(part);
      continue;
    }
    // Its whole named range is claimed when a state will continue it, else what it holds.
    const SampleRange claim = part.has_state ? part.named : part.held;
    if (claim.begin < covered_until) {
      part.why_invalid =
          fmt::format("overlaps an earlier part (samples before {} are taken)", covered_until);
      coverage.invalid.push_back(part);
      continue;
    }
    covered_until = claim.end;
    if (part.has_state && part.held.end < part.named.end) coverage.resume.push_back(part.named);
    coverage.valid.push_back(part);
  }
  std::vector<SampleRange> claimed;
  for (const ScannedPart& part : coverage.valid)
    claimed.push_back(part.has_state ? part.named : part.held);
  coverage.missing = missing_ranges(plan.total, claimed, plan.max_part_samples());
  return coverage;
}

}  // namespace darkroom::submit
