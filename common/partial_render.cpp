#include "common/partial_render.h"

#include <charconv>
#include <limits>

#include "common/error.h"
#include "common/version.h"

namespace darkroom {

namespace {

template <typename T>
const T* find_attribute(const Attributes& attributes, const std::string& name) {
  auto it = attributes.find(name);
  if (it == attributes.end()) return nullptr;
  const T* value = std::get_if<T>(&it->second);
  if (!value) fail("attribute {} has the wrong type", name);
  return value;
}

std::int64_t parse_integer(const std::string& text, const std::string& what) {
  std::int64_t value = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    fail("{}: '{}' is not an integer", what, text);
  return value;
}

}  // namespace

std::string format_ranges(const std::vector<SampleRange>& ranges) {
  std::string text;
  for (const SampleRange& r : ranges) {
    if (!text.empty()) text += ',';
    text += fmt::format("{}-{}", r.begin, r.end);
  }
  return text;
}

std::vector<SampleRange> parse_ranges(const std::string& text) {
  std::vector<SampleRange> ranges;
  if (text.empty()) return ranges;
  std::size_t start = 0;
  while (start <= text.size()) {  // "<=": a trailing comma leaves an empty item, refused below
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    std::string item = text.substr(start, comma - start);
    std::size_t dash = item.find('-');
    if (dash == std::string::npos) fail("darkroom:sampleRanges: '{}' is not BEGIN-END", item);
    SampleRange r{parse_integer(item.substr(0, dash), "darkroom:sampleRanges"),
                  parse_integer(item.substr(dash + 1), "darkroom:sampleRanges")};
    if (r.begin < 0 || r.end < r.begin) fail("darkroom:sampleRanges: '{}' is not a range", item);
    ranges.push_back(r);
    start = comma + 1;
  }
  return ranges;
}

void store_partial_info(const PartialRenderInfo& info, Attributes& attributes) {
  // EXR has no 64-bit integer attribute; 2^31 samples per pixel is far beyond any render.
  if (info.samples < 0 || info.samples > std::numeric_limits<int>::max())
    fail("darkroom:samples: {} samples do not fit the header's int", info.samples);
  attributes["darkroom:samples"] = int(info.samples);
  attributes["darkroom:sampleRanges"] = format_ranges(info.ranges);
  attributes["darkroom:seed"] = std::to_string(info.seed);
  attributes["darkroom:sampler"] = info.sampler;
  attributes["darkroom:sceneHash"] = info.scene_hash;
  attributes["darkroom:maxDepth"] = info.max_depth;
  attributes["darkroom:strategy"] = info.strategy;
  attributes["darkroom:renderSeconds"] = info.render_seconds;
  attributes["darkroom:version"] = std::string(kVersion);
}

bool load_partial_info(const Attributes& attributes, PartialRenderInfo& info) {
  const int* samples = find_attribute<int>(attributes, "darkroom:samples");
  if (!samples) return false;
  info = PartialRenderInfo{};
  info.samples = *samples;
  if (auto* ranges = find_attribute<std::string>(attributes, "darkroom:sampleRanges"))
    info.ranges = parse_ranges(*ranges);
  if (auto* seed = find_attribute<std::string>(attributes, "darkroom:seed"))
  {
    const std::int64_t value = parse_integer(*seed, "darkroom:seed");
    if (value < 0 || value > std::int64_t(std::numeric_limits<std::uint32_t>::max()))
      fail("darkroom:seed: {} is outside 0..{}", value, std::numeric_limits<std::uint32_t>::max());
    info.seed = std::uint32_t(value);
  }
  if (auto* sampler = find_attribute<std::string>(attributes, "darkroom:sampler"))
    info.sampler = *sampler;
  if (auto* hash = find_attribute<std::string>(attributes, "darkroom:sceneHash"))
    info.scene_hash = *hash;
  if (auto* depth = find_attribute<int>(attributes, "darkroom:maxDepth")) info.max_depth = *depth;
  if (auto* strategy = find_attribute<std::string>(attributes, "darkroom:strategy"))
    info.strategy = *strategy;
  if (auto* seconds = find_attribute<double>(attributes, "darkroom:renderSeconds"))
    info.render_seconds = *seconds;
  return true;
}

}  // namespace darkroom
