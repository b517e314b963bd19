#include "renderer/shape/ply_attributes.h"

#include <algorithm>
#include <cstring>

namespace darkroom {

namespace {

// The suffix sequences, indexed [channel][sequence]: x y z w, r g b a, 0 1 2 3, 1 2 3 4.
constexpr const char* kSuffixes[4] = {"xr01", "yg12", "zb23", "wa34"};
constexpr int kRgbaSequence = 1;

int index_of(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

}  // namespace

std::vector<PlyAttributeGroup> group_ply_attributes(const std::string& element,
                                                    const std::vector<std::string>& properties,
                                                    const std::set<std::string>& reserved_in) {
  std::vector<PlyAttributeGroup> groups;
  std::set<std::string> reserved = reserved_in;
  // Unprefixed colours.
  for (const auto& rgb : {std::vector<std::string>{"r", "g", "b", "a"},
                          std::vector<std::string>{"red", "green", "blue", "alpha"}}) {
    const int r = index_of(properties, rgb[0]), g = index_of(properties, rgb[1]),
              b = index_of(properties, rgb[2]);
    if (r < 0 || g < 0 || b < 0) continue;
    groups.push_back({element + "_color", {r, g, b}});
    reserved.insert(rgb.begin(), rgb.end());
    break;
  }
  reserved.insert({"r", "g", "b", "a"});

  std::set<std::string> prefixes_seen;
  PlyAttributeGroup current;
  std::string prefix;
  int sequence = -1;  // which suffix sequence the current run follows; -1: no run
  auto end_run = [&] {
    const std::size_t n = current.properties.size();
    if (sequence >= 0 && (n == 1 || n == 3)) {
      current.name = element + "_" + prefix + (sequence == kRgbaSequence ? "_color" : "");
      groups.push_back(current);
    }
    if (sequence >= 0) prefixes_seen.insert(prefix);
    current = PlyAttributeGroup{};
    sequence = -1;
  };
  for (int i = 0; i < int(properties.size()); ++i) {
    const std::string& name = properties[std::size_t(i)];
    if (reserved.count(name)) continue;
    const std::size_t underscore = name.find_last_of('_');
    if (underscore == std::string::npos || name.size() - underscore != 2) {
      end_run();
      continue;
    }
    const std::string p = name.substr(0, underscore);
    const char suffix = name.back();
    if (sequence >= 0 && p != prefix) end_run();
    if (sequence < 0) {
      if (prefixes_seen.count(p)) continue;  // a prefix's second run: left out
      const char* first = std::strchr(kSuffixes[0], suffix);
      if (!first || suffix == '\0') continue;
      sequence = int(first - kSuffixes[0]);
      prefix = p;
      current.properties = {i};
      continue;
    }
    const std::size_t channel = current.properties.size();
    if (channel >= 4 || kSuffixes[channel][sequence] != suffix) {
      // Out of sequence: the whole run is left out, and the rest of this prefix with it.
      current.properties.clear();
      sequence = -1;
      prefixes_seen.insert(p);
      continue;
    }
    current.properties.push_back(i);
  }
  end_run();
  return groups;
}

}  // namespace darkroom
