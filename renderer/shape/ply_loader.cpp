// A small PLY reader (Turk 1994's format; ascii, binary_little_endian, binary_big_endian):
// element vertex with x, y, z [, nx, ny, nz] [, u, v | s, t | texture_u, texture_v], element
// face with a list property vertex_indices (or vertex_index), polygons fanned into triangles;
// the vertex's and face's other properties become mesh attributes as ply_attributes.h groups
// them (a face's values repeated on each of its triangles); other elements are skipped.
//
// Binary files are read in large blocks straight into the mesh's arrays: a vertex is a record of
// fixed layout, so each wanted property is a load at a known offset (no per-value dispatch), and
// a face of the common layout (uchar count 3, 32-bit indices) is one 12-byte copy. Any other
// layout goes through the per-value reader, which is also the ascii reader.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>

#include "renderer/shape/mesh_io.h"
#include "renderer/shape/ply_attributes.h"

namespace darkroom {

namespace {

// Longest list (polygon) accepted: far beyond any real face, small enough that a corrupt count
// cannot make us loop for minutes reading values a short file does not hold.
constexpr double kMaxListLength = 1 << 20;

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

int type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8:
    case PlyType::UInt8:
      return 1;
    case PlyType::Int16:
    case PlyType::UInt16:
      return 2;
    case PlyType::Int32:
    case PlyType::UInt32:
    case PlyType::Float32:
      return 4;
    case PlyType::Float64:
      return 8;
  }
  return 0;
}

std::optional<PlyType> parse_type(const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::Int8;
  if (t == "uchar" || t == "uint8") return PlyType::UInt8;
  if (t == "short" || t == "int16") return PlyType::Int16;
  if (t == "ushort" || t == "uint16") return PlyType::UInt16;
  if (t == "int" || t == "int32") return PlyType::Int32;
  if (t == "uint" || t == "uint32") return PlyType::UInt32;
  if (t == "float" || t == "float32") return PlyType::Float32;
  if (t == "double" || t == "float64") return PlyType::Float64;
  return std::nullopt;
}

// What a property of the vertex or face element becomes in the mesh.
enum class Role { None, X, Y, Z, NX, NY, NZ, U, V, Indices, Attribute };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::Float32;
  bool list = false;
  PlyType count_type = PlyType::UInt8;
  Role role = Role::None;
  int attribute = -1, channel = 0;  // Role::Attribute: which of the mesh's attributes, channel
};

struct PlyElement {
  std::string name;
  std::int64_t count = 0;
  std::vector<PlyProperty> properties;
  bool has(const char* n) const {
    for (const auto& p : properties)
      if (p.name == n) return true;
    return false;
  }
  // Bytes of one record in a binary file, lists counted as empty (the least a record takes).
  std::int64_t min_record_bytes() const {
    std::int64_t n = 0;
    for (const auto& p : properties) n += type_size(p.list ? p.count_type : p.type);
    return n;
  }
  bool fixed_size() const {
    return std::none_of(properties.begin(), properties.end(), [](const auto& p) { return p.list; });
  }
};

enum class Format { Ascii, LittleEndian, BigEndian };

struct PlyHeader {
  Format format = Format::Ascii;
  std::vector<PlyElement> elements;
  std::vector<MeshAttribute> attributes;  // named and sized, values empty
};

Role vertex_role(const std::string& name, bool uvs) {
  if (name == "x") return Role::X;
  if (name == "y") return Role::Y;
  if (name == "z") return Role::Z;
  if (name == "nx") return Role::NX;
  if (name == "ny") return Role::NY;
  if (name == "nz") return Role::NZ;
  if (!uvs) return Role::None;
  if (name == "u" || name == "s" || name == "texture_u") return Role::U;
  if (name == "v" || name == "t" || name == "texture_v") return Role::V;
  return Role::None;
}

PlyHeader read_header(std::istream& in, const std::string& path, const Location& where) {
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0)
    fail_at(where, fmt::format("'{}' is not a PLY file", path));
  PlyHeader header;
  bool have_format = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "format") {
      std::string f;
      words >> f;
      if (f == "ascii")
        header.format = Format::Ascii;
      else if (f == "binary_little_endian")
        header.format = Format::LittleEndian;
      else if (f == "binary_big_endian")
        header.format = Format::BigEndian;
      else
        fail_at(where, fmt::format("PLY '{}': unknown format '{}'", path, f));
      have_format = true;
    } else if (keyword == "element") {
      PlyElement e;
      words >> e.name >> e.count;
      header.elements.push_back(e);
    } else if (keyword == "property") {
      if (header.elements.empty())
        fail_at(where, fmt::format("PLY '{}': property before any element", path));
      std::string type, count_type, name;
      words >> type;
      const bool list = type == "list";
      if (list) words >> count_type >> type;
      words >> name;
      const auto value_type = parse_type(type);
      const auto list_count_type = list ? parse_type(count_type) : PlyType::UInt8;
      if (!value_type || !list_count_type)
        fail_at(where, fmt::format("PLY '{}': unknown property type in '{}'", path, line));
      header.elements.back().properties.push_back({name, *value_type, list, *list_count_type});
    } else if (keyword == "end_header") {
      break;
    }
  }
  if (!have_format) fail_at(where, fmt::format("PLY '{}' has no format line", path));
  for (PlyElement& e : header.elements) {
    const bool vertex = e.name == "vertex", face = e.name == "face";
    const bool normals = vertex && e.has("nx") && e.has("ny") && e.has("nz");
    const bool uvs = vertex && ((e.has("u") && e.has("v")) || (e.has("s") && e.has("t")) ||
                                (e.has("texture_u") && e.has("texture_v")));
    for (PlyProperty& p : e.properties) {
      if (vertex && !p.list) {
        p.role = vertex_role(p.name, uvs);
        if (!normals && (p.role == Role::NX || p.role == Role::NY || p.role == Role::NZ))
          p.role = Role::None;
      }
      if (face && p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
        p.role = Role::Indices;
    }
    if (!vertex && !face) continue;
    // The remaining scalar properties, grouped into attributes (the others named "").
    std::vector<std::string> names;
    for (const PlyProperty& p : e.properties)
      names.push_back(p.list || p.role != Role::None ? std::string() : p.name);
    for (const PlyAttributeGroup& g : group_ply_attributes(e.name, names, {""})) {
      for (std::size_t c = 0; c < g.properties.size(); ++c) {
        PlyProperty& p = e.properties[std::size_t(g.properties[c])];
        p.role = Role::Attribute;
        p.attribute = int(header.attributes.size());
        p.channel = int(c);
      }
      header.attributes.push_back(MeshAttribute{g.name, int(g.properties.size()), {}});
    }
  }
  return header;
}

// The data section of a binary file in blocks: ensure(n) makes the next n bytes (fewer at the
// end of the file) contiguous at data(), consume(n) steps over them.
class BlockReader {
 public:
  // data_bytes: what the file holds after the header, so that a small file gets a small block.
  BlockReader(std::istream& in, std::size_t data_bytes, const std::string& path,
              const Location& where)
      : in_(in), block_(std::clamp<std::size_t>(data_bytes, 1, kBlock)), path_(path), where_(where) {}

  std::size_t ensure(std::size_t n) {
    if (end_ - pos_ < n) refill(n);
    return std::min(n, end_ - pos_);
  }
  const char* data() const { return buffer_.get() + pos_; }
  void consume(std::size_t n) { pos_ += n; }
  // The next n bytes, or a truncation error.
  const char* take(std::size_t n) {
    if (ensure(n) < n) truncated();
    const char* p = data();
    pos_ += n;
    return p;
  }
  // The next n bytes copied to dst, the bulk read straight from the file.
  void copy_to(void* dst, std::size_t n) {
    const std::size_t have = std::min(n, end_ - pos_);
    if (have > 0) std::memcpy(dst, data(), have);
    pos_ += have;
    if (have < n && !in_.read(static_cast<char*>(dst) + have, std::streamsize(n - have)))
      truncated();
  }
  [[noreturn]] void truncated() const {
    fail_at(where_, fmt::format("PLY '{}' is truncated", path_));
  }

 private:
  static constexpr std::size_t kBlock = 1 << 20;
  void refill(std::size_t n) {
    const std::size_t left = end_ - pos_;
    if (capacity_ < std::max(n, block_)) {
      // Not zeroed: a 1 MiB memset per file was a fifth of loading a scene of 442 small meshes.
      capacity_ = std::max(n, block_);
      auto bigger = std::make_unique_for_overwrite<char[]>(capacity_);
      if (left > 0) std::memcpy(bigger.get(), buffer_.get() + pos_, left);
      buffer_ = std::move(bigger);
    } else if (left > 0) {
      std::memmove(buffer_.get(), buffer_.get() + pos_, left);
    }
    in_.read(buffer_.get() + left, std::streamsize(capacity_ - left));
    pos_ = 0;
    end_ = left + std::size_t(in_.gcount());
  }
  std::istream& in_;
  const std::size_t block_;
  const std::string& path_;
  const Location& where_;
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = 0, pos_ = 0, end_ = 0;
};

template <typename T>
double load_as(const char* p, bool swap) {
  unsigned char bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T v;
  std::memcpy(&v, bytes, sizeof(T));
  return double(v);
}

double load_value(const char* p, PlyType t, bool swap) {
  switch (t) {
    case PlyType::Int8:
      return load_as<std::int8_t>(p, swap);
    case PlyType::UInt8:
      return load_as<std::uint8_t>(p, swap);
    case PlyType::Int16:
      return load_as<std::int16_t>(p, swap);
    case PlyType::UInt16:
      return load_as<std::uint16_t>(p, swap);
    case PlyType::Int32:
      return load_as<std::int32_t>(p, swap);
    case PlyType::UInt32:
      return load_as<std::uint32_t>(p, swap);
    case PlyType::Float32:
      return load_as<float>(p, swap);
    case PlyType::Float64:
      return load_as<double>(p, swap);
  }
  return 0;
}

// One value at a time, from an ascii stream or from a binary file's blocks.
class ValueReader {
 public:
  ValueReader(std::istream& in, BlockReader* binary, bool swap, const std::string& path,
              const Location& where)
      : in_(in), binary_(binary), swap_(swap), path_(path), where_(where) {}
  double read(PlyType type) {
    if (binary_) return load_value(binary_->take(std::size_t(type_size(type))), type, swap_);
    double v;
    if (!(in_ >> v)) fail_at(where_, fmt::format("PLY '{}' ends early or has a bad number", path_));
    return v;
  }

 private:
  std::istream& in_;
  BlockReader* binary_;
  bool swap_;
  const std::string& path_;
  const Location& where_;
};

// Where an element's values go: the float of each vertex role in the element's first vertex
// (mesh arrays already sized), and the distance in floats from one vertex's to the next.
struct VertexArrays {
  V3f* positions = nullptr;
  V3f* normals = nullptr;
  V2f* uvs = nullptr;
  std::vector<MeshAttribute>* attributes = nullptr;  // their values sized for the element
  std::size_t first_vertex = 0;                      // the element's first, in those values
  float* first(const PlyProperty& p) const {
    if (p.role != Role::Attribute) return first(p.role);
    if (!attributes) return nullptr;
    MeshAttribute& a = (*attributes)[std::size_t(p.attribute)];
    return a.values.data() + first_vertex * std::size_t(a.channels) + std::size_t(p.channel);
  }
  std::size_t stride(const PlyProperty& p) const {
    return p.role == Role::Attribute ? std::size_t((*attributes)[std::size_t(p.attribute)].channels)
                                     : stride(p.role);
  }
  float* first(Role role) const {
    switch (role) {
      case Role::X:
        return &positions->x;
      case Role::Y:
        return &positions->y;
      case Role::Z:
        return &positions->z;
      case Role::NX:
        return normals ? &normals->x : nullptr;
      case Role::NY:
        return normals ? &normals->y : nullptr;
      case Role::NZ:
        return normals ? &normals->z : nullptr;
      case Role::U:
        return uvs ? &uvs->x : nullptr;
      case Role::V:
        return uvs ? &uvs->y : nullptr;
      default:
        return nullptr;
    }
  }
  static std::size_t stride(Role role) { return role == Role::U || role == Role::V ? 2 : 3; }
};

class ElementReader {
 public:
  ElementReader(const std::string& path, const Location& where, TriangleMesh& mesh)
      : path_(path), where_(where), mesh_(mesh) {}

  // Records [first, e.count) of an element, value by value (any format and layout).
  void read_records(const PlyElement& e, std::int64_t first, const VertexArrays& vertices,
                    ValueReader& in) {
    std::vector<std::uint32_t> poly;
    // A face's attribute values, by (attribute, channel), appended once per triangle it makes.
    std::vector<std::vector<float>> face_values(mesh_.attributes.size());
    bool face_attributes = false;
    if (e.name == "face")
      for (const PlyProperty& prop : e.properties)
        if (prop.role == Role::Attribute) {
          const MeshAttribute& a = mesh_.attributes[std::size_t(prop.attribute)];
          face_values[std::size_t(prop.attribute)].resize(std::size_t(a.channels));
          face_attributes = true;
        }
    for (std::int64_t i = first; i < e.count; ++i) {
      const std::size_t triangles_before = mesh_.indices.size() / 3;
      for (const PlyProperty& prop : e.properties) {
        if (!prop.list) {
          const double v = in.read(prop.type);
          if (face_attributes && prop.role == Role::Attribute) {
            face_values[std::size_t(prop.attribute)][std::size_t(prop.channel)] = float(v);
          } else if (float* dst = vertices.positions ? vertices.first(prop) : nullptr) {
            dst[std::size_t(i) * vertices.stride(prop)] = float(v);
          }
          continue;
        }
        // Counts and indices are checked as doubles: converting a negative, fractional or
        // huge value to an integer type would be undefined behaviour, not an error.
        const double count = in.read(prop.count_type);
        if (!(count >= 0 && count <= kMaxListLength && count == std::floor(count)))
          fail_at(where_, fmt::format("PLY '{}' has a list of length {} in element '{}'", path_,
                                      count, e.name));
        poly.clear();
        for (int k = 0; k < int(count); ++k) {
          const double v = in.read(prop.type);
          if (prop.role != Role::Indices) continue;
          if (!(v >= 0 && v <= double(std::numeric_limits<std::uint32_t>::max()) &&
                v == std::floor(v)))
            fail_at(where_, fmt::format("PLY '{}' has a face with vertex index {}", path_, v));
          poly.push_back(std::uint32_t(v));
        }
        for (std::size_t k = 2; k < poly.size(); ++k)
          mesh_.indices.insert(mesh_.indices.end(), {poly[0], poly[k - 1], poly[k]});
      }
      if (!face_attributes) continue;
      for (std::size_t t = triangles_before; t < mesh_.indices.size() / 3; ++t)
        for (std::size_t a = 0; a < face_values.size(); ++a)
          mesh_.attributes[a].values.insert(mesh_.attributes[a].values.end(),
                                            face_values[a].begin(), face_values[a].end());
    }
  }

  // A binary vertex element without lists: each wanted property loaded at its offset in the
  // fixed-size records, block by block; x, y, z alone in native floats are the array's bytes.
  void read_vertices(const PlyElement& e, const VertexArrays& vertices, BlockReader& in,
                     bool swap) {
    struct Field {
      std::size_t offset;
      PlyType type;
      float* dst;
      std::size_t stride;
    };
    std::vector<Field> fields;
    std::size_t record = 0;
    for (const PlyProperty& p : e.properties) {
      if (float* dst = vertices.first(p))
        fields.push_back({record, p.type, dst, vertices.stride(p)});
      record += std::size_t(type_size(p.type));
    }
    const auto n = std::size_t(e.count);
    const bool native_floats =
        !swap && std::all_of(fields.begin(), fields.end(),
                             [](const Field& f) { return f.type == PlyType::Float32; });
    static_assert(sizeof(V3f) == 12 && sizeof(V2f) == 8);
    if (native_floats && record == 12 && fields.size() == 3 &&
        fields[0].dst == &vertices.positions->x && fields[1].dst == &vertices.positions->y &&
        fields[2].dst == &vertices.positions->z) {
      in.copy_to(vertices.positions, 12 * n);
      return;
    }
    const std::size_t batch = std::max<std::size_t>(1, kBlockBytes / record);
    for (std::size_t first = 0; first < n; first += batch) {
      const std::size_t count = std::min(batch, n - first);
      const char* bytes = in.take(count * record);
      for (const Field& f : fields) {
        float* dst = f.dst + first * f.stride;
        const char* src = bytes + f.offset;
        if (native_floats) {
          for (std::size_t i = 0; i < count; ++i)
            std::memcpy(dst + i * f.stride, src + i * record, 4);
        } else {
          for (std::size_t i = 0; i < count; ++i)
            dst[i * f.stride] = float(load_value(src + i * record, f.type, swap));
        }
      }
    }
  }

  // A binary face element whose one property is a list of native 32-bit indices with a
  // one-byte count: triangles copied 12 bytes at a time, straight into the index array; from
  // the first record of another length (a polygon) on, read_records takes the rest.
  void read_faces(const PlyElement& e, BlockReader& in, ValueReader& values) {
    constexpr std::size_t kRecord = 13;
    const bool is_signed = e.properties[0].type == PlyType::Int32;
    const auto n = std::size_t(e.count);
    const std::size_t base = mesh_.indices.size();
    mesh_.indices.resize(base + 3 * n);
    std::size_t done = 0;
    while (done < n) {
      const std::size_t max = std::min(kBlockBytes / kRecord, n - done);
      const std::size_t available = in.ensure(max * kRecord) / kRecord;
      const char* bytes = in.data();
      std::uint32_t* dst = mesh_.indices.data() + base + 3 * done;
      std::size_t k = 0;
      for (; k < available && bytes[kRecord * k] == 3; ++k)
        std::memcpy(dst + 3 * k, bytes + kRecord * k + 1, 12);
      if (is_signed)  // a negative index is an error, as read_records reports it
        for (std::size_t j = 0; j < 3 * k; ++j)
          if (std::int32_t(dst[j]) < 0)
            fail_at(where_, fmt::format("PLY '{}' has a face with vertex index {}", path_,
                                        std::int32_t(dst[j])));
      in.consume(kRecord * k);
      done += k;
      if (k < max) break;  // a polygon, or the end of the file
    }
    mesh_.indices.resize(base + 3 * done);
    if (done < n) read_records(e, std::int64_t(done), VertexArrays{}, values);
  }

 private:
  static constexpr std::size_t kBlockBytes = 1 << 20;
  const std::string& path_;
  const Location& where_;
  TriangleMesh& mesh_;
};

bool one_byte(PlyType t) { return t == PlyType::UInt8 || t == PlyType::Int8; }

}  // namespace

TriangleMesh load_ply(const std::string& path, const Location& where) {
  // As load_obj: a device such as /dev/zero would feed the header reader forever.
  if (!std::filesystem::is_regular_file(path))
    fail_at(where, fmt::format("mesh file '{}' does not exist or is not a regular file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) fail_at(where, fmt::format("mesh file '{}' does not exist or cannot be read", path));
  const PlyHeader header = read_header(in, path, where);
  const bool binary = header.format != Format::Ascii;
  const bool swap = binary && (header.format == Format::BigEndian) ==
                                  (std::endian::native == std::endian::little);
  // What the data section can hold bounds every count before anything is allocated: a header
  // may promise billions of vertices in a file of a few bytes.
  std::error_code error;
  const auto file_bytes = std::int64_t(std::filesystem::file_size(path, error));
  const std::int64_t data_bytes = std::max<std::int64_t>(0, file_bytes - std::int64_t(in.tellg()));
  BlockReader blocks(in, std::size_t(data_bytes), path, where);
  ValueReader values(in, binary ? &blocks : nullptr, swap, path, where);
  TriangleMesh mesh;
  mesh.attributes = header.attributes;
  ElementReader reader(path, where, mesh);
  for (const PlyElement& e : header.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    // An element without properties occupies no bytes, so the file cannot bound its count:
    // "element vertex 3000000000" alone would take minutes and gigabytes of (0, 0, 0).
    if (e.properties.empty() && e.count > 0) {
      if (is_vertex)
        fail_at(where, fmt::format("PLY '{}': element vertex has no properties", path));
      continue;
    }
    if (e.count <= 0) continue;
    const std::int64_t least = binary ? e.min_record_bytes() : std::int64_t(e.properties.size());
    if (e.count > data_bytes / least) {
      if (binary) blocks.truncated();
      fail_at(where, fmt::format("PLY '{}' ends early or has a bad number", path));
    }
    VertexArrays vertices;
    if (is_vertex) {
      const auto n = std::size_t(e.count);
      auto role_of = [&](Role r) {
        return std::any_of(e.properties.begin(), e.properties.end(),
                           [&](const PlyProperty& p) { return p.role == r; });
      };
      mesh.positions.resize(mesh.positions.size() + n);
      vertices.positions = mesh.positions.data() + mesh.positions.size() - n;
      if (role_of(Role::NX)) {
        mesh.normals.resize(mesh.normals.size() + n);
        vertices.normals = mesh.normals.data() + mesh.normals.size() - n;
      }
      if (role_of(Role::U)) {
        mesh.uvs.resize(mesh.uvs.size() + n);
        vertices.uvs = mesh.uvs.data() + mesh.uvs.size() - n;
      }
      vertices.attributes = &mesh.attributes;
      vertices.first_vertex = mesh.positions.size() - n;
      for (const PlyProperty& p : e.properties)
        if (p.role == Role::Attribute && p.channel == 0) {
          MeshAttribute& a = mesh.attributes[std::size_t(p.attribute)];
          a.values.resize((vertices.first_vertex + n) * std::size_t(a.channels));
        }
    }
    if (binary && is_vertex && e.fixed_size()) {
      reader.read_vertices(e, vertices, blocks, swap);
    } else if (binary && !swap && is_face && e.properties.size() == 1 &&
               e.properties[0].role == Role::Indices && one_byte(e.properties[0].count_type) &&
               (e.properties[0].type == PlyType::Int32 ||
                e.properties[0].type == PlyType::UInt32)) {
      reader.read_faces(e, blocks, values);
    } else {
      reader.read_records(e, 0, vertices, values);
    }
  }
  std::uint32_t largest = 0;
  for (std::uint32_t index : mesh.indices) largest = std::max(largest, index);
  if (!mesh.indices.empty() && largest >= mesh.positions.size())
    for (std::uint32_t index : mesh.indices)
      if (index >= mesh.positions.size())
        fail_at(where, fmt::format("PLY '{}' has a face with vertex index {} of {}", path, index,
                                   mesh.positions.size()));
  return mesh;
}

}  // namespace darkroom
