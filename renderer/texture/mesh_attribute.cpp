#include "renderer/texture/mesh_attribute.h"

namespace darkroom {

const MeshAttribute* find_mesh_attribute(const std::vector<MeshAttribute>& attributes,
                                         const std::string& name) {
  for (const MeshAttribute& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

Color eval_mesh_attribute(const std::string& name, const MeshAttributeSite& site) {
  if (!site.attributes) return Color(0);
  const MeshAttribute* a = find_mesh_attribute(*site.attributes, name);
  if (!a) return Color(0);
  auto value = [&](std::uint32_t element) {
    const float* v = a->values.data() + std::size_t(element) * std::size_t(a->channels);
    return a->channels == 1 ? Color(v[0]) : Color(v[0], v[1], v[2]);
  };
  if (a->per_face()) return value(site.triangle);
  const float b1 = site.barycentric.x, b2 = site.barycentric.y;
  return value(site.vertices[0]) * (1 - b1 - b2) + value(site.vertices[1]) * b1 +
         value(site.vertices[2]) * b2;
}

}  // namespace darkroom
