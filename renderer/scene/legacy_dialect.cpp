#include "renderer/scene/legacy_dialect.h"

#include <fmt/format.h>

#include <set>

namespace darkroom {

namespace {

// Where torrey's first mark is in the objects of 0.x files (empty when there is none).
std::string torrey_mark(const SceneObject& o, std::set<const SceneObject*>& seen) {
  if (!seen.insert(&o).second) return {};
  if (!o.mitsuba3) {
    static const std::set<std::string> torrey_bsdfs = {
        "mirror", "blinn", "blinnphong", "blinn_phong", "blinn_microfacet", "blinnphong_microfacet"};
    if (o.tag == "background") return fmt::format("{}: <background>", o.where.str());
    if (o.tag == "bsdf" && torrey_bsdfs.count(o.type))
      return fmt::format("{}: bsdf '{}'", o.where.str(), o.type);
    if (o.tag == "bsdf" && (o.type == "plastic" || o.type == "phong")) {
      for (const Property& p : o.properties)
        if (p.name == "reflectance")
          return fmt::format("{}: {} '{}'", p.where.str(), o.type, p.spelled);
      for (const ObjectChild& c : o.children)
        if (c.name == "reflectance") return fmt::format("{}: {} 'reflectance'", c.object->where.str(), o.type);
    }
  }
  for (const ObjectChild& c : o.children) {
    std::string mark = torrey_mark(*c.object, seen);
    if (!mark.empty()) return mark;
  }
  return {};
}

void mark_torrey(SceneObject& o, std::set<const SceneObject*>& seen, bool& any) {
  if (!seen.insert(&o).second) return;
  if (!o.mitsuba3) {
    any = true;
    o.torrey = true;
  }
  for (const ObjectChild& c : o.children) mark_torrey(*c.object, seen, any);
}

bool has_legacy(const SceneObject& o, std::set<const SceneObject*>& seen) {
  if (!seen.insert(&o).second) return false;
  if (!o.mitsuba3) return true;
  for (const ObjectChild& c : o.children)
    if (has_legacy(*c.object, seen)) return true;
  return false;
}

}  // namespace

DialectChoice apply_legacy_dialect(XmlScene& scene, LegacyDialect dialect) {
  DialectChoice choice;
  std::set<const SceneObject*> seen;
  for (const auto& o : scene.objects)
    if (choice.reason.empty()) choice.reason = torrey_mark(*o, seen);
  seen.clear();
  for (const auto& o : scene.objects) choice.has_legacy_files |= has_legacy(*o, seen);
  const bool by_rule = !choice.reason.empty();
  choice.torrey = dialect == LegacyDialect::Auto ? by_rule : dialect == LegacyDialect::Torrey;
  choice.overridden = choice.has_legacy_files && choice.torrey != by_rule;
  if (choice.torrey) {
    seen.clear();
    bool any = false;
    for (const auto& o : scene.objects) mark_torrey(*o, seen, any);
  }
  return choice;
}

}  // namespace darkroom
