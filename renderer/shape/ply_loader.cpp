// A small PLY reader (Turk 1994's format; ascii, binary_little_endian, binary_big_endian):
// element vertex with x, y, z [, nx, ny, nz] [, u, v | s, t | texture_u, texture_v], element
// face with a list property vertex_indices (or vertex_index), polygons fanned into triangles;
// other elements and properties are skipped.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "renderer/shape/mesh_io.h"

namespace darkroom {

namespace {

// Longest list (polygon) accepted: far beyond any real face, small enough that a corrupt count
// cannot make us loop for minutes reading values a short file does not hold.
constexpr double kMaxListLength = 1 << 20;

struct PlyProperty {
  std::string name, type, count_type;  // count_type non-empty for lists
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
};

int type_size(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32")
    return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

class PlyInput {
 public:
  PlyInput(std::istream& in, int format, const std::string& path, const Location& where)
      : in_(in), format_(format), path_(path), where_(where) {}

  double read(const std::string& type) {
    if (format_ == 0) {
      double v;
      if (!(in_ >> v))
        fail_at(where_, fmt::format("PLY '{}' ends early or has a bad number", path_));
      return v;
    }
    unsigned char bytes[8];
    int n = type_size(type);
    if (!in_.read(reinterpret_cast<char*>(bytes), n))
      fail_at(where_, fmt::format("PLY '{}' is truncated", path_));
    bool swap = (format_ == 2) == (std::endian::native == std::endian::little);
    if (swap) std::reverse(bytes, bytes + n);
    auto as = [&](auto v) {
      std::memcpy(&v, bytes, sizeof(v));
      return double(v);
    };
    if (type == "char" || type == "int8") return as(std::int8_t());
    if (type == "uchar" || type == "uint8") return as(std::uint8_t());
    if (type == "short" || type == "int16") return as(std::int16_t());
    if (type == "ushort" || type == "uint16") return as(std::uint16_t());
    if (type == "int" || type == "int32") return as(std::int32_t());
    if (type == "uint" || type == "uint32") return as(std::uint32_t());
    if (type == "float" || type == "float32") return as(float());
    return as(double());
  }

 private:
  std::istream& in_;
  int format_;  // 0 ascii, 1 little endian, 2 big endian
  const std::string& path_;
  const Location& where_;
};

}  // namespace

TriangleMesh load_ply(const std::string& path, const Location& where) {
  // As load_obj: a device such as /dev/zero would feed the header reader forever.
  if (!std::filesystem::is_regular_file(path))
    fail_at(where, fmt::format("mesh file '{}' does not exist or is not a regular file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_at(where, fmt::format("mesh file '{}' does not exist or cannot be read", path));
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0)
    fail_at(where, fmt::format("'{}' is not a PLY file", path));
  int format = -1;
  std::vector<PlyElement> elements;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string f;
      words >> f;
      format = f == "ascii"                  ? 0
               : f == "binary_little_endian" ? 1
               : f == "binary_big_endian"    ? 2
                                             : -1;
      if (format < 0) fail_at(where, fmt::format("PLY '{}': unknown format '{}'", path, f));
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty())
        fail_at(where, fmt::format("PLY '{}': property before any element", path));
      PlyProperty p;
      words >> p.type;
      if (p.type == "list") words >> p.count_type >> p.type;
      words >> p.name;
      if (type_size(p.type) == 0 || (!p.count_type.empty() && type_size(p.count_type) == 0))
        fail_at(where, fmt::format("PLY '{}': unknown property type in '{}'", path, line));
      elements.back().properties.push_back(p);
    } else if (keyword == "end_header") {
      break;
    }
  }
  if (format < 0) fail_at(where, fmt::format("PLY '{}' has no format line", path));
  PlyInput input(in, format, path, where);
  TriangleMesh mesh;
  for (const PlyElement& e : elements) {
    bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    auto has = [&](const char* n) {
      for (const auto& p : e.properties)
        if (p.name == n) return true;
      return false;
    };
    bool normals = is_vertex && has("nx") && has("ny") && has("nz");
    bool uvs = is_vertex && ((has("u") && has("v")) || (has("s") && has("t")) ||
                             (has("texture_u") && has("texture_v")));
    // An element without properties occupies no bytes, so the file cannot bound its count:
    // "element vertex 3000000000" alone would take minutes and gigabytes of (0, 0, 0).
    if (e.properties.empty() && e.count > 0) {
      if (is_vertex)
        fail_at(where, fmt::format("PLY '{}': element vertex has no properties", path));
      continue;
    }
    for (std::int64_t i = 0; i < e.count; ++i) {
      V3f p(0), n(0);
      V2f uv(0, 0);
      for (const PlyProperty& prop : e.properties) {
        if (!prop.count_type.empty()) {
          // Counts and indices are checked as doubles: converting a negative, fractional or
          // huge value to an integer type would be undefined behaviour, not an error.
          const double count = input.read(prop.count_type);
          if (!(count >= 0 && count <= kMaxListLength && count == std::floor(count)))
            fail_at(where, fmt::format("PLY '{}' has a list of length {} in element '{}'", path,
                                       count, e.name));
          const bool indices =
              is_face && (prop.name == "vertex_indices" || prop.name == "vertex_index");
          std::vector<std::uint32_t> poly;
          for (int k = 0; k < int(count); ++k) {
            const double v = input.read(prop.type);
            if (!indices) continue;
            if (!(v >= 0 && v <= double(std::numeric_limits<std::uint32_t>::max()) &&
                  v == std::floor(v)))
              fail_at(where, fmt::format("PLY '{}' has a face with vertex index {}", path, v));
            poly.push_back(std::uint32_t(v));
          }
          for (std::size_t k = 2; k < poly.size(); ++k)
            mesh.indices.insert(mesh.indices.end(), {poly[0], poly[k - 1], poly[k]});
          continue;
        }
        double v = input.read(prop.type);
        const std::string& name = prop.name;
        if (name == "x")
          p.x = float(v);
        else if (name == "y")
          p.y = float(v);
        else if (name == "z")
          p.z = float(v);
        else if (name == "nx")
          n.x = float(v);
        else if (name == "ny")
          n.y = float(v);
        else if (name == "nz")
          n.z = float(v);
        else if (name == "u" || name == "s" || name == "texture_u")
          uv.x = float(v);
        else if (name == "v" || name == "t" || name == "texture_v")
          uv.y = float(v);
      }
      if (is_vertex) {
        mesh.positions.push_back(p);
        if (normals) mesh.normals.push_back(n);
        if (uvs) mesh.uvs.push_back(uv);
      }
    }
  }
  for (std::uint32_t index : mesh.indices)
    if (index >= mesh.positions.size())
      fail_at(where, fmt::format("PLY '{}' has a face with vertex index {} of {}", path, index,
                                 mesh.positions.size()));
  return mesh;
}

}  // namespace darkroom
