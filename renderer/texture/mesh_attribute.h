// Mesh attributes, read by Mitsuba 3's `mesh_attribute` texture: values a mesh file gives per
// vertex or per face beyond positions, normals and uvs, named vertex_NAME or face_NAME (the PLY
// loader's grouping of properties), of 1 or 3 channels. A lookup takes the hit triangle's value
// (face_*) or its vertices' values interpolated with the hit's barycentrics (vertex_*).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

struct MeshAttribute {
  std::string name;  // vertex_NAME or face_NAME
  int channels = 1;  // 1 or 3
  std::vector<float> values;  // `channels` per vertex, or per triangle
  bool per_face() const { return name.rfind("face_", 0) == 0; }
};

// Where on a mesh a texture is looked up: its attributes, the triangle, its three vertex indices
// and the barycentrics (b1, b2) of the point (the weights of vertices 1 and 2).
struct MeshAttributeSite {
  const std::vector<MeshAttribute>* attributes = nullptr;
  std::uint32_t triangle = 0;
  std::array<std::uint32_t, 3> vertices{};
  V2f barycentric{0, 0};
};

// nullptr when absent.
const MeshAttribute* find_mesh_attribute(const std::vector<MeshAttribute>& attributes,
                                         const std::string& name);
// The value at the site (a 1-channel attribute as a grey colour); 0 where the site has no such
// attribute (the parser refuses that case beforehand).
Color eval_mesh_attribute(const std::string& name, const MeshAttributeSite& site);

}  // namespace darkroom
