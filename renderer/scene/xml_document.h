// Reading Mitsuba scene XML — the 0.6 dialect (torrey's) and Mitsuba 3's — into generic objects with typed,
// located properties: <default>/$name substitution (overridden by -D), <include>, <ref>, and
// every value element (float, integer, boolean, string, rgb, srgb, spectrum, point, vector,
// transform). Turning objects into BSDFs, shapes etc. is scene_parser.cpp's job; every object
// remembers which properties were read so the rest can be reported with file and line.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "renderer/math.h"

namespace darkroom {

struct Location {
  std::string file;
  int line = 0;
  std::string str() const;  // "file:line"
};

// A user error at a place in a scene file: "file:line: reason".
[[noreturn]] void fail_at(const Location& where, const std::string& reason);

// Colours and points are both Imath V3f: the colour is wrapped so the variant tells them apart.
struct ColorValue {
  Color rgb;
};

struct Property {
  // name in Mitsuba 3's snake_case spelling (0.6 files' camelCase translated), spelled as written;
  // tag: float, integer, boolean, string, rgb, point, vector, transform
  std::string name, spelled, tag;
  Location where;
  std::variant<double, std::int64_t, bool, std::string, ColorValue, V3f, M44f> value;
  bool used = false;
};

struct SceneObject;

struct ObjectChild {
  std::string name;  // the name= of the element or of the <ref> (e.g. a texture's parameter)
  std::shared_ptr<SceneObject> object;
  mutable bool looked_up = false;  // found by children_with (or a builder's loop over all)
};

struct SceneObject {
  std::string tag, type, id;
  Location where;
  bool mitsuba3 = false;  // read from a Mitsuba 2/3 file: where torrey and Mitsuba differ, Mitsuba's meaning
  // Read from a 0.x file of a scene in torrey's dialect (legacy_dialect.h): torrey's models
  // where torrey and Mitsuba 0.5/0.6 differ; false in Mitsuba 0.x and 3 files.
  bool torrey = false;
  std::vector<Property> properties;
  std::vector<ObjectChild> children;
  bool reported = false;  // unused properties already reported (shared objects are built once)

  // Typed getters: the default when absent, a located UserError when present with another type.
  // Every getter marks the property used.
  bool has(const std::string& name) const;
  double get_float(const std::string& name, double fallback);
  std::int64_t get_integer(const std::string& name, std::int64_t fallback);
  bool get_boolean(const std::string& name, bool fallback);
  std::string get_string(const std::string& name, const std::string& fallback);
  Color get_color(const std::string& name, const Color& fallback);
  V3f get_point(const std::string& name, const V3f& fallback);
  M44f get_transform(const std::string& name, const M44f& fallback);
  Property* find(const std::string& name);
  // Children with this tag (and name, when given), in document order; marks them looked up.
  std::vector<std::shared_ptr<SceneObject>> children_with(const std::string& tag,
                                                          const std::string& name = {}) const;
  // Appends "file:line: <tag> '<type>': parameter 'x' is not supported; ignored" per unused
  // property, and a like warning per nested object no builder looked up (a texture given for a
  // parameter the model does not read must not pass silently).
  void report_unused(std::vector<std::string>& warnings);
};

struct XmlScene {
  std::vector<std::shared_ptr<SceneObject>> objects;  // top-level objects in document order
  std::vector<std::string> files;                     // every XML file read (for the hash)
  std::vector<std::string> warnings;
  std::map<std::string, std::string> parameters;  // after <default> and -D
  std::string root;                               // read_scene_xml's root, for the builder
  std::string scene_file;                         // the file read_scene_xml was given
  std::vector<std::string> search_folders;        // <path value="..."/>, in document order
};

// Mitsuba 3's file resolver (src/core/fresolver.cpp, and the parser's <include> and <path>): an
// absolute name as it is; a relative one is looked for in the <path> folders (the last declared
// first), then in the scene file's folder, then in the current working directory; an <include>
// (include = true) first beside the file that includes it, as Mitsuba prepends that folder.
// Not Mitsuba's, tried last: beside the included file that names it (Mitsuba loses an included
// file's folder once it is read). The first that exists is taken; when none does, the first
// candidate (so the error names it). With a confinement root (see read_scene_xml) the working
// directory is not searched, and a located UserError follows when the result leaves root.
std::string resolve_scene_path(const std::string& filename, const Location& written_at,
                               const std::string& scene_file,
                               const std::vector<std::string>& search_folders,
                               const std::string& root, bool include = false);

// Parses path and everything it includes. defines (-D name=value) override <default>.
// root: when not empty, every file the scene names (includes here; meshes and textures in the
// builder) must lie inside that folder, else a located UserError. For scenes from untrusted
// sources, such as the fuzz targets' inputs, which could otherwise name /dev/zero or
// /dev/stdin. The check is lexical: links inside the folder are trusted.
XmlScene read_scene_xml(const std::string& path, const std::map<std::string, std::string>& defines,
                        const std::string& root = {});

// UserError at `where` when root is not empty and `file` (normalised) is not inside it.
void check_inside_root(const std::string& root, const std::string& file, const Location& where);

// Parses a list of numbers separated by commas and/or whitespace; located UserError on bad text.
std::vector<double> parse_numbers(const std::string& text, const Location& where);

}  // namespace darkroom
