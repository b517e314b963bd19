#include "renderer/bsdf/ior.h"

#include <algorithm>
#include <cctype>

namespace darkroom {

const std::vector<NamedIor>& named_iors() {
  static const std::vector<NamedIor> table = {
      {"vacuum", 1.0},
      {"helium", 1.000036},
      {"hydrogen", 1.000132},
      {"air", 1.000277},
      {"carbon dioxide", 1.00045},
      {"water", 1.3330},
      {"acetone", 1.36},
      {"ethanol", 1.361},
      {"carbon tetrachloride", 1.461},
      {"glycerol", 1.4729},
      {"benzene", 1.501},
      {"silicone oil", 1.52045},
      {"bromine", 1.661},
      {"water ice", 1.31},
      {"fused quartz", 1.458},
      {"pyrex", 1.470},
      {"acrylic glass", 1.49},
      {"polypropylene", 1.49},
      {"bk7", 1.5046},
      {"sodium chloride", 1.544},
      {"amber", 1.55},
      {"pet", 1.5750},
      {"diamond", 2.419},
  };
  return table;
}

std::optional<double> find_ior(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  for (const NamedIor& entry : named_iors())
    if (lower == entry.name) return entry.value;
  return std::nullopt;
}

const NamedConductor* find_conductor(const std::string& name) {
  for (const NamedConductor& entry : named_conductors())
    if (name == entry.name) return &entry;
  return nullptr;
}

}  // namespace darkroom
