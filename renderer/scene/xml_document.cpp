// Reading a scene's XML files: includes, <default>, <path>, <alias> and ids at the top level of
// each file, and the objects with their property elements (the values themselves are read by
// xml_text.cpp, xml_colors.cpp and xml_transform.cpp).
#include "renderer/scene/xml_document.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"
#include "renderer/scene/xml_reading.h"

namespace darkroom {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxFilesRead = 1000;

const std::set<std::string> kObjectTags = {
    "bsdf",       "shape",   "emitter",    "texture", "sensor", "film",      "sampler",
    "integrator", "rfilter", "background", "medium",  "phase",  "subsurface"};

// <integer value="...">: optional spaces and '+', then a decimal integer.
std::int64_t parse_integer(const std::string& s, const Location& where) {
  std::int64_t v = 0;
  const char* first = s.data();
  const char* last = s.data() + s.size();
  while (first < last && std::isspace(static_cast<unsigned char>(*first))) ++first;
  while (last > first && std::isspace(static_cast<unsigned char>(last[-1]))) --last;
  if (first < last && *first == '+') ++first;
  auto [end, ec] = std::from_chars(first, last, v);
  if (ec != std::errc() || end != last || first == last)
    fail_at(where, fmt::format("'{}' is not an integer", s));
  return v;
}

// <boolean value="...">: true or false in any case.
bool parse_boolean(std::string s, const Location& where) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  if (s != "true" && s != "false") fail_at(where, fmt::format("'{}' is not true or false", s));
  return s == "true";
}

class Reader {
 public:
  Reader(XmlScene& out, const std::map<std::string, std::string>& defines) : out_(out) {
    out_.parameters = defines;
  }

  // includer_mitsuba3: the dialect of the including file, which a versionless included file
  // keeps (Mitsuba 3 upgrades only files that say they are older).
  void read_file(const std::string& path, const Location* included_from, int depth,
                 bool includer_mitsuba3 = false) {
    SourceFile& file = load_file(path, included_from, depth);
    pugi::xml_node root = file.doc.document_element();
    const bool object_root = included_from && root && kObjectTags.count(root.name());
    if (!root || (std::string(root.name()) != "scene" && !object_root))
      fail("{}:1: the root element is not <scene>", path);
    const std::string version = attr(file, root, "version", false);
    file.mitsuba3 = version.empty() ? includer_mitsuba3 : is_mitsuba3_version(version, file.at(root));
    if (object_root) {  // Mitsuba 3 includes may hold a single object instead of a scene
      out_.objects.push_back(read_object(file, root));
      return;
    }
    for (pugi::xml_node node : root.children())
      if (node.type() == pugi::node_element) read_top_level(file, node, depth);
  }

 private:
  // The file's text and XML tree, kept in sources_ for the rest of the reading.
  SourceFile& load_file(const std::string& path, const Location* included_from, int depth) {
    if (depth > 32) fail_at(*included_from, "includes nested more than 32 deep (a cycle?)");
    // The depth limit stops cycles, not repeats: files that each include the next twice are
    // read 2^depth times.
    if (++files_read_ > kMaxFilesRead)
      fail_at(*included_from, fmt::format("more than {} files included (the same ones again "
                                          "and again?)", kMaxFilesRead));
    auto source = std::make_unique<SourceFile>();
    source->path = path;
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      if (included_from)
        fail_at(*included_from, fmt::format("cannot open included file '{}'", path));
      fail("{}: cannot open scene file", path);
    }
    std::stringstream buffer;
    buffer << in.rdbuf();
    source->text = buffer.str();
    source->line_starts.push_back(0);
    for (std::size_t i = 0; i < source->text.size(); ++i)
      if (source->text[i] == '\n') source->line_starts.push_back(i + 1);
    pugi::xml_parse_result result =
        source->doc.load_buffer(source->text.data(), source->text.size());
    if (!result)
      fail("{}:{}: malformed XML: {}", path, source->line_of(result.offset), result.description());
    out_.files.push_back(path);
    sources_.push_back(std::move(source));
    return *sources_.back();
  }

  // One element at the top level of a <scene>.
  void read_top_level(const SourceFile& file, const pugi::xml_node& node, int depth) {
    std::string tag = node.name();
    Location where = file.at(node);
    if (tag == "default") {
      std::string name = attr(file, node, "name", true), value = attr(file, node, "value", true);
      // -D wins over <default>; the first <default> of a name wins over later ones.
      out_.parameters.emplace(name, value);
    } else if (tag == "include") {
      read_file(resolve(attr(file, node, "filename", true), where, true), &where, depth + 1,
                file.mitsuba3);
    } else if (tag == "path") {
      add_search_folder(attr(file, node, "value", true), where);
    } else if (tag == "alias") {
      const std::string id = attr(file, node, "id", true), as = attr(file, node, "as", true);
      auto it = ids_.find(id);
      if (it == ids_.end())
        fail_at(where, fmt::format("<alias id=\"{}\"> names no object defined before it", id));
      remember_id(as, it->second, where);
    } else if (kObjectTags.count(tag)) {
      auto object = read_object(file, node);
      out_.objects.push_back(object);
    } else if (tag == "ref") {
      out_.warnings.push_back(
          fmt::format("{}: a top-level <ref> does nothing; ignored", where.str()));
    } else if (file.mitsuba3) {
      fail_at(where, fmt::format("unknown element <{}> (Mitsuba 3 refuses it too)", tag));
    } else {
      out_.warnings.push_back(fmt::format("{}: unknown element <{}> ignored", where.str(), tag));
    }
  }

  std::string resolve(const std::string& filename, const Location& where,
                      bool include = false) const {
    return resolve_scene_path(filename, where, out_.scene_file, out_.search_folders, out_.root,
                              include);
  }

  std::string attr(const SourceFile& file, const pugi::xml_node& node, const char* name,
                   bool required) const {
    return attribute(out_, file, node, name, required);
  }

  // Mitsuba's <path>: relative to the file that declares it, else found as files are; it must
  // exist. Later files (and later <path>s) search it.
  void add_search_folder(const std::string& value, const Location& where) {
    fs::path folder(value);
    if (folder.is_relative()) {
      folder = fs::path(where.file).parent_path() / folder;
      std::error_code ignored;
      if (!fs::is_directory(folder, ignored)) folder = resolve(value, where);
    }
    const std::string normal = folder.lexically_normal().string();
    check_inside_root(out_.root, normal, where);
    std::error_code ignored;
    if (!fs::is_directory(normal, ignored))
      fail_at(where, fmt::format("<path> folder '{}' does not exist", normal));
    out_.search_folders.push_back(normal);
  }

  // Mitsuba 3 refuses a second object of one id; 0.6 files keep the last one, as before.
  void remember_id(const std::string& id, const std::shared_ptr<SceneObject>& object,
                   const Location& where) {
    auto [it, inserted] = ids_.emplace(id, object);
    if (inserted) return;
    if (object->mitsuba3)
      fail_at(where, fmt::format("id '{}' is used twice (first at {})", id,
                                 it->second->where.str()));
    it->second = object;
  }

  std::shared_ptr<SceneObject> read_object(const SourceFile& file, const pugi::xml_node& node) {
    auto object = std::make_shared<SceneObject>();
    object->tag = node.name();
    object->type = attr(file, node, "type", false);
    object->id = attr(file, node, "id", false);
    object->where = file.at(node);
    object->mitsuba3 = file.mitsuba3;
    for (pugi::xml_node child : node.children())
      if (child.type() == pugi::node_element) read_object_child(file, child, *object);
    if (!object->id.empty()) remember_id(object->id, object, object->where);
    return object;
  }

  // A nested object, a <ref> to one, or a property element of `object`.
  void read_object_child(const SourceFile& file, const pugi::xml_node& child, SceneObject& object) {
    std::string tag = child.name();
    Location where = file.at(child);
    if (kObjectTags.count(tag)) {
      object.children.push_back(
          {parameter_name(file, attr(file, child, "name", false)), read_object(file, child)});
      return;
    }
    if (tag == "ref") {
      std::string id = attr(file, child, "id", true);
      auto it = ids_.find(id);
      if (it == ids_.end())
        fail_at(where, fmt::format("<ref id=\"{}\"> names no object defined before it", id));
      object.children.push_back({parameter_name(file, attr(file, child, "name", false)), it->second});
      return;
    }
    if (tag == "include" || tag == "default" || tag == "path" || tag == "alias")
      fail_at(where, fmt::format("<{}> inside an object is not supported; put it at the top "
                                 "level of the file", tag));
    Property p;
    p.tag = tag;
    p.where = where;
    p.spelled = attr(file, child, "name", true);
    p.name = parameter_name(file, p.spelled);
    warn_unknown_attributes(out_, file, child);
    if (tag == "float") {
      auto v = parse_numbers(attr(file, child, "value", true), where);
      if (v.size() != 1) fail_at(where, fmt::format("float '{}' is not one number", p.name));
      p.value = v[0];
    } else if (tag == "integer") {
      p.value = parse_integer(attr(file, child, "value", true), where);
    } else if (tag == "boolean") {
      p.value = parse_boolean(attr(file, child, "value", true), where);
    } else if (tag == "string") {
      p.value = attr(file, child, "value", true);
    } else if (tag == "rgb" || tag == "srgb" || tag == "spectrum" || tag == "color") {
      p.value = ColorValue{read_color(out_, file, child, tag, object.tag == "emitter")};
      p.tag = "rgb";
    } else if (tag == "point" || tag == "vector") {
      p.value = read_xyz(out_, file, child, 0);
    } else if (tag == "transform") {
      p.value = read_transform(out_, file, child);
    } else if (tag == "blackbody") {
      fail_at(where, "<blackbody> spectra are not supported; give the colour as <rgb>");
    } else if (file.mitsuba3) {
      fail_at(where, fmt::format("unknown element <{}> (Mitsuba 3 refuses it too)", tag));
    } else {
      object.properties.push_back(p);  // kept so report_unused names it
      out_.warnings.push_back(fmt::format("{}: unknown element <{}> ignored", where.str(), tag));
      object.properties.back().used = true;
      return;
    }
    for (const Property& existing : object.properties)
      if (existing.name == p.name)
        fail_at(where, fmt::format("parameter '{}' given twice (first at line {})", p.name,
                                   existing.where.line));
    object.properties.push_back(std::move(p));
  }

  XmlScene& out_;
  int files_read_ = 0;
  std::vector<std::unique_ptr<SourceFile>> sources_;
  std::map<std::string, std::shared_ptr<SceneObject>> ids_;
};

}  // namespace

XmlScene read_scene_xml(const std::string& path, const std::map<std::string, std::string>& defines,
                        const std::string& root) {
  XmlScene scene;
  scene.root = root;
  scene.scene_file = path;
  Reader reader(scene, defines);
  reader.read_file(path, nullptr, 0);
  return scene;
}

}  // namespace darkroom
