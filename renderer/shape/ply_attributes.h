// Which of a PLY element's properties form mesh attributes, by Mitsuba 3's rules (its ply.cpp):
//  - r, g, b (or red, green, blue; an alpha a / alpha is left out) form ELEMENT_color;
//  - a run of consecutive properties PREFIX_S whose one-letter suffixes S follow one of the
//    sequences x y z w, r g b a, 0 1 2 3, 1 2 3 4 from its first letter forms ELEMENT_PREFIX
//    (ELEMENT_PREFIX_color for r g b a), when it has 1 or 3 of them;
//  - anything else (no suffix, another suffix, a prefix seen before, 2 or 4 fields) is left out,
//    as Mitsuba leaves it out (with a warning there).
// ELEMENT is "vertex" or "face"; `reserved` names (positions, normals, uvs, indices) are skipped.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace darkroom {

struct PlyAttributeGroup {
  std::string name;             // e.g. vertex_color, face_weight
  std::vector<int> properties;  // indices into the element's property list, one per channel
};

std::vector<PlyAttributeGroup> group_ply_attributes(const std::string& element,
                                                    const std::vector<std::string>& properties,
                                                    const std::set<std::string>& reserved);

}  // namespace darkroom
