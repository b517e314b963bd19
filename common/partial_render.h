// What a partial-sample render file says about itself, shared by render (writer) and exrmerge.
//
// A partial EXR holds the mean over samples [offset, offset + spp) of every pixel, in channels
// R, G, B, and the per-pixel mean of the squared sample values in moment2.R, moment2.G,
// moment2.B (so a merge can estimate the standard error). Header attributes, all prefixed
// "darkroom:", are listed below with their EXR types.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "common/image.h"

namespace darkroom {

struct SampleRange {
  std::int64_t begin = 0, end = 0;  // [begin, end)
  std::int64_t count() const { return end - begin; }
  bool operator==(const SampleRange&) const = default;
};

struct PartialRenderInfo {
  std::int64_t samples = 0;          // darkroom:samples (int): samples per pixel in this file
  std::vector<SampleRange> ranges;   // darkroom:sampleRanges (string): "0-64,128-192"
  std::uint32_t seed = 0;            // darkroom:seed (string, decimal; EXR has no unsigned int)
  // darkroom:sampler (string): "sobol" or "independent" (renderer/sampler.h). Files written
  // before the attribute existed were all independent, and read so.
  std::string sampler = "independent";
  std::string scene_hash;            // darkroom:sceneHash (string, hex)
  int max_depth = -1;                // darkroom:maxDepth (int)
  // darkroom:strategy (string): how direct light was estimated, "mis", "bsdf" or "light"
  // (render --strategy). Files written before the attribute existed were all MIS, and read so.
  std::string strategy = "mis";
  double render_seconds = 0;         // darkroom:renderSeconds (double)
};

inline constexpr const char* kMoment2Channels[3] = {"moment2.R", "moment2.G", "moment2.B"};

// Writes info into attributes (plus darkroom:version).
void store_partial_info(const PartialRenderInfo& info, Attributes& attributes);
// Reads info back; returns false when the attributes are not a Darkroom partial render
// (no darkroom:samples). Malformed values are a UserError naming the attribute.
bool load_partial_info(const Attributes& attributes, PartialRenderInfo& info);

std::string format_ranges(const std::vector<SampleRange>& ranges);
std::vector<SampleRange> parse_ranges(const std::string& text);  // UserError on bad text

}  // namespace darkroom
