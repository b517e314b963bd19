// Typed, located access to an object's properties (pbrt-v4's ParameterDictionary idea): each
// getter names its default, marks the property used, and what nobody used is reported.
#include <fmt/format.h>

#include "renderer/scene/xml_document.h"

namespace darkroom {

namespace {

template <typename T>
const T& expect(Property& p, const char* type_name) {
  p.used = true;
  const T* v = std::get_if<T>(&p.value);
  if (!v)
    fail_at(p.where, fmt::format("parameter '{}' must be {}, not <{}>", p.spelled, type_name, p.tag));
  return *v;
}

}  // namespace

Property* SceneObject::find(const std::string& name) {
  for (Property& p : properties)
    if (p.name == name) return &p;
  return nullptr;
}

bool SceneObject::has(const std::string& name) const {
  for (const Property& p : properties)
    if (p.name == name) return true;
  return false;
}

double SceneObject::get_float(const std::string& name, double fallback) {
  Property* p = find(name);
  if (!p) return fallback;
  if (auto* i =
          std::get_if<std::int64_t>(&p->value)) {  // <integer> where a float is expected is fine
    p->used = true;
    return double(*i);
  }
  return expect<double>(*p, "a <float>");
}

std::int64_t SceneObject::get_integer(const std::string& name, std::int64_t fallback) {
  Property* p = find(name);
  return p ? expect<std::int64_t>(*p, "an <integer>") : fallback;
}

bool SceneObject::get_boolean(const std::string& name, bool fallback) {
  Property* p = find(name);
  return p ? expect<bool>(*p, "a <boolean>") : fallback;
}

std::string SceneObject::get_string(const std::string& name, const std::string& fallback) {
  Property* p = find(name);
  return p ? expect<std::string>(*p, "a <string>") : fallback;
}

Color SceneObject::get_color(const std::string& name, const Color& fallback) {
  Property* p = find(name);
  if (!p) return fallback;
  if (auto* f = std::get_if<double>(&p->value)) {  // a <float> is a grey colour
    p->used = true;
    return Color(float(*f));
  }
  return expect<ColorValue>(*p, "a colour (<rgb>, <srgb> or <spectrum>)").rgb;
}

V3f SceneObject::get_point(const std::string& name, const V3f& fallback) {
  Property* p = find(name);
  return p ? expect<V3f>(*p, "a <point>") : fallback;
}

M44f SceneObject::get_transform(const std::string& name, const M44f& fallback) {
  Property* p = find(name);
  return p ? expect<M44f>(*p, "a <transform>") : fallback;
}

std::vector<std::shared_ptr<SceneObject>> SceneObject::children_with(
    const std::string& child_tag, const std::string& name) const {
  std::vector<std::shared_ptr<SceneObject>> found;
  for (const ObjectChild& c : children)
    if (c.object->tag == child_tag && (name.empty() || c.name == name)) {
      c.looked_up = true;
      found.push_back(c.object);
    }
  return found;
}

void SceneObject::report_unused(std::vector<std::string>& warnings) {
  if (reported) return;
  reported = true;
  for (const Property& p : properties)
    if (!p.used)
      warnings.push_back(fmt::format("{}: {} '{}': parameter '{}' is not supported; ignored",
                                     p.where.str(), tag, type, p.spelled));
  for (const ObjectChild& c : children)
    if (!c.looked_up)
      warnings.push_back(fmt::format("{}: {} '{}': nested <{}>{} is not supported; ignored",
                                     c.object->where.str(), tag, type, c.object->tag,
                                     c.name.empty() ? "" : fmt::format(" '{}'", c.name)));
}

}  // namespace darkroom
