#include "renderer/scene/xml_document.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <pugixml.hpp>
#include <set>
#include <sstream>

#include "common/error.h"
#include "renderer/color.h"

namespace darkroom {

namespace fs = std::filesystem;

std::string Location::str() const { return fmt::format("{}:{}", file, line); }

void fail_at(const Location& where, const std::string& reason) {
  fail("{}: {}", where.str(), reason);
}

std::vector<double> parse_numbers(const std::string& text, const Location& where) {
  std::vector<double> values;
  const char* p = text.data();
  const char* end = p + text.size();
  while (p < end) {
    while (p < end && (*p == ',' || std::isspace(static_cast<unsigned char>(*p)))) ++p;
    if (p == end) break;
    if (*p == '+') ++p;  // from_chars does not take a leading '+'
    double v = 0;
    auto [next, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() ||
        (next < end && *next != ',' && !std::isspace(static_cast<unsigned char>(*next))))
      fail_at(where, fmt::format("'{}' is not a number or list of numbers", text));
    if (!std::isfinite(v)) fail_at(where, fmt::format("'{}' is not a finite number", text));
    values.push_back(v);
    p = next;
  }
  return values;
}

namespace {

// One XML file: its text (kept for pugixml's byte offsets -> line numbers).
struct SourceFile {
  std::string path, text;
  std::vector<std::size_t> line_starts;
  pugi::xml_document doc;
  bool mitsuba3 = false;  // <scene version="2.x"> or "3.x": parameter names are snake_case
  int line_of(std::ptrdiff_t offset) const {
    auto it = std::upper_bound(line_starts.begin(), line_starts.end(),
                               std::size_t(std::max<std::ptrdiff_t>(offset, 0)));
    return int(it - line_starts.begin());
  }
  Location at(const pugi::xml_node& node) const {
    return Location{path, line_of(node.offset_debug())};
  }
};

constexpr std::size_t kMaxValueBytes = 64 * 1024;
constexpr int kMaxFilesRead = 1000;

const std::set<std::string> kObjectTags = {
    "bsdf",       "shape",   "emitter",    "texture", "sensor", "film",      "sampler",
    "integrator", "rfilter", "background", "medium",  "phase",  "subsurface"};

// Mitsuba 0.x/1.x files (torrey's dialect; also files without a version) name parameters in
// camelCase, Mitsuba 2 and 3 in snake_case. Names are kept in Mitsuba 3's spelling, so 0.6 names
// are translated as Mitsuba 3's own upgrade script does: a lower-case letter or digit followed by
// an upper-case one gains an underscore, runs of capitals stay one word (intIOR -> int_ior).
std::string snake_case_name(const std::string& name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    const bool upper = std::isupper(static_cast<unsigned char>(c));
    if (upper && i > 0 &&
        (std::islower(static_cast<unsigned char>(name[i - 1])) ||
         std::isdigit(static_cast<unsigned char>(name[i - 1]))))
      out += '_';
    out += char(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

bool is_mitsuba3_version(const std::string& version, const Location& where) {
  if (version.empty()) return false;
  int major = 0;
  auto [end, ec] = std::from_chars(version.data(), version.data() + version.size(), major);
  if (ec != std::errc() || (end != version.data() + version.size() && *end != '.'))
    fail_at(where, fmt::format("scene version '{}' is not a version number", version));
  if (major > 3) fail_at(where, fmt::format("scene version '{}' is newer than Mitsuba 3", version));
  return major >= 2;
}

std::string parameter_name(const SourceFile& file, const std::string& name) {
  return file.mitsuba3 ? name : snake_case_name(name);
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
    pugi::xml_node root = source->doc.document_element();
    SourceFile& file = *source;
    const bool object_root = included_from && root && kObjectTags.count(root.name());
    if (!root || (std::string(root.name()) != "scene" && !object_root))
      fail("{}:1: the root element is not <scene>", path);
    const std::string version = attr(file, root, "version", false);
    file.mitsuba3 = version.empty() ? includer_mitsuba3 : is_mitsuba3_version(version, file.at(root));
    sources_.push_back(std::move(source));
    if (object_root) {  // Mitsuba 3 includes may hold a single object instead of a scene
      out_.objects.push_back(read_object(file, root));
      return;
    }
    for (pugi::xml_node node : root.children()) {
      if (node.type() != pugi::node_element) continue;
      std::string tag = node.name();
      Location where = file.at(node);
      if (tag == "default") {
        std::string name = attr(file, node, "name", true), value = attr(file, node, "value", true);
        // -D wins over <default>; the first <default> of a name wins over later ones.
        out_.parameters.emplace(name, value);
      } else if (tag == "include") {
        read_file(resolve(attr(file, node, "filename", true), where), &where, depth + 1,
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
  }

  std::string resolve(const std::string& filename, const Location& where) const {
    return resolve_scene_path(filename, where, out_.scene_file, out_.search_folders, out_.root);
  }

 private:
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

  // An attribute value after $name substitution.
  std::string attr(const SourceFile& file, const pugi::xml_node& node, const char* name,
                   bool required) {
    pugi::xml_attribute a = node.attribute(name);
    if (!a) {
      if (required)
        fail_at(file.at(node), fmt::format("<{}> needs the attribute '{}'", node.name(), name));
      return {};
    }
    std::string text = a.value(), result;
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (text[i] != '$') {
        result += text[i];
        continue;
      }
      std::size_t j = i + 1;
      while (j < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[j])) || text[j] == '_'))
        ++j;
      std::string key = text.substr(i + 1, j - i - 1);
      auto it = out_.parameters.find(key);
      if (key.empty() || it == out_.parameters.end())
        fail_at(file.at(node),
                fmt::format("parameter '${}' is not defined (no <default> and no -D)", key));
      result += it->second;
      // A <default> may use earlier ones, so each line can double a value: 40 lines of
      // value="$a$a" would ask for terabytes. No honest value comes near this.
      if (result.size() > kMaxValueBytes)
        fail_at(file.at(node), fmt::format("attribute '{}' is longer than {} KiB after $ "
                                           "substitution", name, kMaxValueBytes / 1024));
      i = j - 1;
    }
    return result;
  }

  // Value elements take name, value, and x/y/z for points; anything else is reported.
  void warn_unknown_attributes(const SourceFile& file, const pugi::xml_node& node) {
    static const std::set<std::string> known = {"name", "value", "x", "y", "z"};
    for (pugi::xml_attribute a : node.attributes())
      if (!known.count(a.name()) &&
          !(std::string(node.name()) == "spectrum" && std::string(a.name()) == "filename"))
        out_.warnings.push_back(fmt::format("{}: attribute '{}' of <{}> is not supported; ignored",
                                            file.at(node).str(), a.name(), node.name()));
  }

  V3f read_xyz(const SourceFile& file, const pugi::xml_node& node, float missing) {
    Location where = file.at(node);
    std::string value = attr(file, node, "value", false);
    if (!value.empty()) {
      auto v = parse_numbers(value, where);
      if (v.size() == 1) return V3f(float(v[0]));
      if (v.size() != 3) fail_at(where, fmt::format("'{}' is not 1 or 3 numbers", value));
      return V3f(float(v[0]), float(v[1]), float(v[2]));
    }
    V3f r(missing);
    const char* axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      std::string s = attr(file, node, axes[k], false);
      if (!s.empty()) {
        auto v = parse_numbers(s, where);
        if (v.size() != 1) fail_at(where, fmt::format("{}='{}' is not a number", axes[k], s));
        r[k] = float(v[0]);
      }
    }
    return r;
  }

  // A sampled spectrum as the file's dialect reads it: white-balanced for 0.6 files (as
  // always), as Mitsuba 3's RGB modes do for its files (clamped to [0, 1] unless emitted or an
  // index of refraction; clamping is a warning there too).
  Color spectrum_color(const SourceFile& file, const pugi::xml_node& node,
                       const std::vector<std::pair<float, float>>& samples, bool within_emitter) {
    if (!file.mitsuba3) return spectrum_to_rgb(samples);
    static const std::set<std::string> unbounded = {"eta", "k", "int_ior", "ext_ior"};
    const bool bounded = !within_emitter && !unbounded.count(attr(file, node, "name", false));
    bool clamped = false;
    const Color rgb = spectrum_to_rgb_mitsuba3(samples, bounded, &clamped);
    if (clamped)
      out_.warnings.push_back(fmt::format("{}: spectrum outside the sRGB gamut clamped to ({}, {}, "
                                          "{}), as Mitsuba 3 does", file.at(node).str(), rgb.x,
                                          rgb.y, rgb.z));
    return rgb;
  }

  Color read_color(const SourceFile& file, const pugi::xml_node& node, const std::string& tag,
                   bool within_emitter) {
    Location where = file.at(node);
    if (tag == "spectrum" && node.attribute("type"))
      fail_at(where, fmt::format("spectrum plugins (<spectrum type=\"{}\">) are not supported; "
                                 "give the colour as <rgb>", attr(file, node, "type", false)));
    if (tag == "spectrum" && node.attribute("filename")) {
      if (node.attribute("value"))
        fail_at(where, "<spectrum> takes a value or a filename, not both");
      return spectrum_color(file, node, read_spectrum_file(attr(file, node, "filename", true), where),
                            within_emitter);
    }
    std::string value = attr(file, node, "value", true);
    if (tag == "spectrum") {
      if (value.find(':') == std::string::npos) {
        auto v = parse_numbers(value, where);
        if (v.size() != 1)
          fail_at(
              where,
              fmt::format("spectrum '{}' is neither one value nor wavelength:value pairs", value));
        return Color(float(v[0]));
      }
      // Pairs separated by commas and/or spaces, as Mitsuba tokenizes them.
      std::vector<std::pair<float, float>> samples;
      std::string item, separated = value;
      std::replace(separated.begin(), separated.end(), ',', ' ');
      std::stringstream list(separated);
      while (list >> item) {
        std::size_t colon = item.find(':');
        if (colon == std::string::npos)
          fail_at(where, fmt::format("spectrum entry '{}' is not wavelength:value", item));
        auto l = parse_numbers(item.substr(0, colon), where),
             v = parse_numbers(item.substr(colon + 1), where);
        if (l.size() != 1 || v.size() != 1)
          fail_at(where, fmt::format("spectrum entry '{}' is not wavelength:value", item));
        samples.emplace_back(float(l[0]), float(v[0]));
      }
      std::sort(samples.begin(), samples.end());
      return spectrum_color(file, node, samples, within_emitter);
    }
    Color c;
    if (!value.empty() && value[0] == '#') {  // Mitsuba's hexadecimal sRGB form, #rrggbb
      if (value.size() != 7) fail_at(where, fmt::format("'{}' is not #rrggbb", value));
      for (int k = 0; k < 3; ++k) {
        unsigned v = 0;
        auto [p, ec] = std::from_chars(value.data() + 1 + 2 * k, value.data() + 3 + 2 * k, v, 16);
        if (ec != std::errc() || p != value.data() + 3 + 2 * k)
          fail_at(where, fmt::format("'{}' is not #rrggbb", value));
        c[k] = float(v) / 255.0f;
      }
      return srgb_to_linear(c);
    }
    auto v = parse_numbers(value, where);
    if (v.size() == 1)
      c = Color(float(v[0]));
    else if (v.size() == 3)
      c = Color(float(v[0]), float(v[1]), float(v[2]));
    else
      fail_at(where, fmt::format("colour '{}' is not 1 or 3 numbers", value));
    return tag == "srgb" ? srgb_to_linear(c) : c;
  }

  // Mitsuba's .spd file: "wavelength value" per line, '#' comments, wavelengths increasing.
  std::vector<std::pair<float, float>> read_spectrum_file(const std::string& name,
                                                          const Location& where) {
    const std::string path = resolve(name, where);
    std::error_code ignored;
    if (!fs::is_regular_file(path, ignored))
      fail_at(where, fmt::format("spectrum file '{}' does not exist or is not a regular file", path));
    std::ifstream in(path);
    std::vector<std::pair<float, float>> samples;
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      line = line.substr(0, line.find('#'));
      const Location at{path, number};
      auto v = parse_numbers(line, at);
      if (v.empty()) continue;
      if (v.size() != 2) fail_at(at, "a spectrum file line is not 'wavelength value'");
      if (!samples.empty() && !(v[0] > samples.back().first))
        fail_at(at, "spectrum wavelengths must increase");
      samples.emplace_back(float(v[0]), float(v[1]));
      if (samples.size() > 100000) fail_at(at, "more than 100000 spectrum samples");
    }
    if (samples.empty()) fail_at(where, fmt::format("spectrum file '{}' has no samples", path));
    out_.files.push_back(path);
    return samples;
  }

  // Mitsuba 3's lookat without 'up': any vector perpendicular to the view direction, the
  // first of the orthonormal basis of Duff et al. 2017, "Building an Orthonormal Basis,
  // Revisited" (JCGT 6(1)), listing 3.
  static V3f perpendicular(const V3f& n) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z), b = n.x * n.y * a;
    return V3f(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  }

  // Mitsuba applies a transform's children in order, each on the left (column vectors); in
  // Imath's row-vector convention that is M = M * T.
  M44f read_transform(const SourceFile& file, const pugi::xml_node& node) {
    M44f m;  // identity
    for (pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      std::string tag = child.name();
      Location where = file.at(child);
      M44f t;
      if (tag == "translate") {
        t.setTranslation(read_xyz(file, child, 0));
      } else if (tag == "scale") {
        t.setScale(read_xyz(file, child, 1));
      } else if (tag == "rotate") {
        V3f axis = read_xyz(file, child, 0);
        auto angle = parse_numbers(attr(file, child, "angle", true), where);
        if (angle.size() != 1 || axis.length() == 0)
          fail_at(where, "<rotate> needs an axis and one angle");
        t.setAxisAngle(normalize(axis), float(angle[0]) * kPi / 180);
      } else if (tag == "matrix") {
        auto v = parse_numbers(attr(file, child, "value", true), where);
        // Mitsuba 3 also takes 9 numbers: the 3x3 linear part, no translation.
        const int n = v.size() == 9 && file.mitsuba3 ? 3 : 4;
        if (int(v.size()) != n * n)
          fail_at(where, fmt::format("<matrix> has {} numbers, not 16{}", v.size(),
                                     file.mitsuba3 ? " or 9" : ""));
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c)
            t[c][r] = float(v[n * r + c]);  // Mitsuba row-major A; Imath A^T
      } else if (tag == "lookAt" || tag == "lookat") {
        auto vec = [&](const char* name) {
          auto v = parse_numbers(attr(file, child, name, true), where);
          if (v.size() != 3) fail_at(where, fmt::format("lookAt {} is not 3 numbers", name));
          return V3f(float(v[0]), float(v[1]), float(v[2]));
        };
        V3f origin = vec("origin"), target = vec("target");
        V3f dir = target - origin;
        if (dir.length() == 0) fail_at(where, "lookAt origin and target are the same point");
        dir = normalize(dir);
        // Without 'up', 0.6 files have always been read with +y; Mitsuba 3 takes any
        // perpendicular (a zero 'up' too).
        V3f up = child.attribute("up") ? vec("up") : file.mitsuba3 ? V3f(0) : V3f(0, 1, 0);
        if (file.mitsuba3 && up.length() == 0) up = perpendicular(dir);
        V3f left = cross(normalize(up), dir);
        if (left.length() < 1e-6f) fail_at(where, "lookAt up is parallel to the view direction");
        left = normalize(left);
        V3f new_up = cross(dir, left);
        t = M44f(left.x, left.y, left.z, 0, new_up.x, new_up.y, new_up.z, 0, dir.x, dir.y, dir.z, 0,
                 origin.x, origin.y, origin.z, 1);
      } else {
        fail_at(where, fmt::format("unknown transform element <{}>", tag));
      }
      m = m * t;
    }
    return m;
  }

  std::shared_ptr<SceneObject> read_object(const SourceFile& file, const pugi::xml_node& node) {
    auto object = std::make_shared<SceneObject>();
    object->tag = node.name();
    object->type = attr(file, node, "type", false);
    object->id = attr(file, node, "id", false);
    object->where = file.at(node);
    object->mitsuba3 = file.mitsuba3;
    for (pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_element) continue;
      std::string tag = child.name();
      Location where = file.at(child);
      if (kObjectTags.count(tag)) {
        object->children.push_back(
            {parameter_name(file, attr(file, child, "name", false)), read_object(file, child)});
        continue;
      }
      if (tag == "ref") {
        std::string id = attr(file, child, "id", true);
        auto it = ids_.find(id);
        if (it == ids_.end())
          fail_at(where, fmt::format("<ref id=\"{}\"> names no object defined before it", id));
        object->children.push_back({parameter_name(file, attr(file, child, "name", false)), it->second});
        continue;
      }
      if (tag == "include" || tag == "default" || tag == "path" || tag == "alias")
        fail_at(where, fmt::format("<{}> inside an object is not supported; put it at the top "
                                   "level of the file", tag));
      Property p;
      p.tag = tag;
      p.where = where;
      p.spelled = attr(file, child, "name", true);
      p.name = parameter_name(file, p.spelled);
      warn_unknown_attributes(file, child);
      if (tag == "float") {
        auto v = parse_numbers(attr(file, child, "value", true), where);
        if (v.size() != 1) fail_at(where, fmt::format("float '{}' is not one number", p.name));
        p.value = v[0];
      } else if (tag == "integer") {
        std::string s = attr(file, child, "value", true);
        std::int64_t v = 0;
        const char* first = s.data();
        const char* last = s.data() + s.size();
        while (first < last && std::isspace(static_cast<unsigned char>(*first))) ++first;
        while (last > first && std::isspace(static_cast<unsigned char>(last[-1]))) --last;
        if (first < last && *first == '+') ++first;
        auto [end, ec] = std::from_chars(first, last, v);
        if (ec != std::errc() || end != last || first == last)
          fail_at(where, fmt::format("'{}' is not an integer", s));
        p.value = v;
      } else if (tag == "boolean") {
        std::string s = attr(file, child, "value", true);
        std::transform(s.begin(), s.end(), s.begin(),
                       [](unsigned char c) { return char(std::tolower(c)); });
        if (s != "true" && s != "false")
          fail_at(where, fmt::format("'{}' is not true or false", s));
        p.value = s == "true";
      } else if (tag == "string") {
        p.value = attr(file, child, "value", true);
      } else if (tag == "rgb" || tag == "srgb" || tag == "spectrum" || tag == "color") {
        p.value = ColorValue{read_color(file, child, tag, object->tag == "emitter")};
        p.tag = "rgb";
      } else if (tag == "point" || tag == "vector") {
        p.value = read_xyz(file, child, 0);
      } else if (tag == "transform") {
        p.value = read_transform(file, child);
      } else if (tag == "blackbody") {
        fail_at(where, "<blackbody> spectra are not supported; give the colour as <rgb>");
      } else if (file.mitsuba3) {
        fail_at(where, fmt::format("unknown element <{}> (Mitsuba 3 refuses it too)", tag));
      } else {
        object->properties.push_back(p);  // kept so report_unused names it
        out_.warnings.push_back(fmt::format("{}: unknown element <{}> ignored", where.str(), tag));
        object->properties.back().used = true;
        continue;
      }
      for (const Property& existing : object->properties)
        if (existing.name == p.name)
          fail_at(where, fmt::format("parameter '{}' given twice (first at line {})", p.name,
                                     existing.where.line));
      object->properties.push_back(std::move(p));
    }
    if (!object->id.empty()) remember_id(object->id, object, object->where);
    return object;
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
