// Mitsuba's .serialized meshes (the format its `serialized` plugin documents): per mesh a
// little-endian header (uint16 0x041C, uint16 version 3 or 4) and a zlib stream of flags,
// (v4) a name, vertex and triangle counts and the arrays; at the end of the file a table of
// mesh offsets and the mesh count. Written for hostile files: every count is checked against
// the bytes that could hold it before anything is allocated.
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "renderer/shape/mesh_io.h"

namespace darkroom {

namespace {

constexpr std::uint16_t kSerializedMagic = 0x041C;
enum SerializedFlags : std::uint32_t {
  kHasNormals = 0x0001,
  kHasTexcoords = 0x0002,
  kHasColors = 0x0008,
  kFaceNormals = 0x0010,
  kSinglePrecision = 0x1000,
  kDoublePrecision = 0x2000,
};
// DEFLATE expands at most ~1032:1, so a stream of n bytes cannot hold more than this.
constexpr std::uint64_t kMaxInflateRatio = 1100;

template <typename T>
T little_endian(const unsigned char* p) {
  T v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= T(p[i]) << (8 * i);
  return v;
}

// Inflates the zlib stream starting at `data` on demand.
class Inflater {
 public:
  Inflater(const unsigned char* data, std::size_t size, std::string path, Location where)
      : path_(std::move(path)), where_(std::move(where)), available_(size) {
    stream_.next_in = const_cast<unsigned char*>(data);
    stream_.avail_in = uInt(std::min<std::size_t>(size, 0x7fffffff));
    if (inflateInit(&stream_) != Z_OK) error("zlib cannot start");
  }
  ~Inflater() { inflateEnd(&stream_); }
  Inflater(const Inflater&) = delete;
  Inflater& operator=(const Inflater&) = delete;

  // The most bytes the rest of the stream could still inflate to.
  std::uint64_t capacity() const { return std::uint64_t(available_) * kMaxInflateRatio + 4096; }

  void read(void* out, std::size_t bytes) {
    stream_.next_out = static_cast<unsigned char*>(out);
    while (bytes > 0) {
      const std::size_t chunk = std::min<std::size_t>(bytes, 1u << 30);
      stream_.avail_out = uInt(chunk);
      while (stream_.avail_out > 0) {
        const int status = inflate(&stream_, Z_NO_FLUSH);
        if (status == Z_STREAM_END && stream_.avail_out > 0) error("the data end early");
        if (status != Z_OK && status != Z_STREAM_END)
          error(fmt::format("corrupt compressed data ({})", stream_.msg ? stream_.msg : "zlib"));
      }
      bytes -= chunk;
    }
  }
  template <typename T>
  T read() {
    unsigned char bytes[sizeof(T)];
    read(bytes, sizeof(T));
    return little_endian<T>(bytes);
  }
  [[noreturn]] void error(const std::string& reason) const {
    fail_at(where_, fmt::format("cannot read serialized mesh '{}': {}", path_, reason));
  }

 private:
  z_stream stream_{};
  std::string path_;
  Location where_;
  std::size_t available_;
};

// n values of `dimension` floats or doubles, as floats.
std::vector<float> read_reals(Inflater& in, std::uint64_t n, int dimension, bool doubles) {
  std::vector<float> out(n * dimension);
  if (!doubles) {
    in.read(out.data(), out.size() * sizeof(float));  // little-endian host (x86-64, arm64)
    return out;
  }
  std::vector<double> wide(n * dimension);
  in.read(wide.data(), wide.size() * sizeof(double));
  for (std::size_t i = 0; i < wide.size(); ++i) out[i] = float(wide[i]);
  return out;
}

}  // namespace

TriangleMesh load_serialized(const std::string& path, std::int64_t shape_index,
                             const Location& where, bool* face_normals) {
  static_assert(sizeof(float) == 4 && sizeof(double) == 8);
  auto error = [&](const std::string& reason) {
    fail_at(where, fmt::format("cannot read serialized mesh '{}': {}", path, reason));
  };
  std::error_code ignored;
  if (!std::filesystem::is_regular_file(path, ignored))
    fail_at(where, fmt::format("mesh file '{}' does not exist or is not a regular file", path));
  std::ifstream file(path, std::ios::binary);
  std::vector<unsigned char> data((std::istreambuf_iterator<char>(file)),
                                  std::istreambuf_iterator<char>());
  if (data.size() < 4) error("the file is too short");
  const std::uint16_t version = little_endian<std::uint16_t>(&data[2]);
  if (little_endian<std::uint16_t>(&data[0]) != kSerializedMagic)
    error("not a serialized mesh (no 0x041C header)");
  if (version != 3 && version != 4) error(fmt::format("unknown format version {}", version));
  if (shape_index < 0) error(fmt::format("shape_index {} is negative", shape_index));

  std::uint64_t offset = 0;
  if (shape_index > 0) {
    // The end-of-file table: offsets (uint64 in v4, uint32 in v3), then the mesh count.
    if (data.size() < 8) error("no end-of-file table");
    const std::uint32_t count = little_endian<std::uint32_t>(&data[data.size() - 4]);
    if (std::uint64_t(shape_index) >= count)
      error(fmt::format("shape_index {} is past the file's {} meshes", shape_index, count));
    const std::uint64_t entry = version == 4 ? 8 : 4;
    const std::uint64_t table = entry * count + 4;
    if (table > data.size()) error("the end-of-file table is longer than the file");
    const unsigned char* at = &data[data.size() - table + entry * std::uint64_t(shape_index)];
    offset = version == 4 ? little_endian<std::uint64_t>(at) : little_endian<std::uint32_t>(at);
    // Compared without adding to the file's offset: offset + 4 wraps for offsets near 2^64 (found
    // by fuzz_serialized: an offset of 2^64 - 1 passed the check and indexed data[-1]).
    if (offset > data.size() - table || data.size() - table - offset < 4)
      error("a mesh offset points past the meshes");
    if (little_endian<std::uint16_t>(&data[offset]) != kSerializedMagic ||
        little_endian<std::uint16_t>(&data[offset + 2]) != version)
      error(fmt::format("no mesh header at offset {}", offset));
  }

  Inflater in(&data[offset + 4], data.size() - offset - 4, path, where);
  const std::uint32_t flags = in.read<std::uint32_t>();
  if (version == 4) {
    std::size_t length = 0;
    while (in.read<char>() != 0)
      if (++length > 65536) error("the mesh name is longer than 64 KiB");
  }
  const std::uint64_t vertices = in.read<std::uint64_t>(), triangles = in.read<std::uint64_t>();
  if (vertices > 0xffffffffu) error(fmt::format("{} vertices (more than 2^32)", vertices));
  const bool doubles = (flags & kDoublePrecision) != 0;
  const std::uint64_t real = doubles ? 8 : 4;
  int per_vertex = 3;
  if (flags & kHasNormals) per_vertex += 3;
  if (flags & kHasTexcoords) per_vertex += 2;
  if (flags & kHasColors) per_vertex += 3;
  // Checked before allocating: what the counts ask for must fit in what the stream can inflate.
  if (triangles > in.capacity() / 12 || vertices * real * per_vertex + triangles * 12 > in.capacity())
    error(fmt::format("{} vertices and {} triangles cannot fit in the file's {} bytes", vertices,
                      triangles, data.size()));

  TriangleMesh mesh;
  const std::vector<float> positions = read_reals(in, vertices, 3, doubles);
  mesh.positions.resize(vertices);
  for (std::size_t v = 0; v < vertices; ++v)
    mesh.positions[v] = V3f(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
  if (flags & kHasNormals) {
    const std::vector<float> normals = read_reals(in, vertices, 3, doubles);
    mesh.normals.resize(vertices);
    for (std::size_t v = 0; v < vertices; ++v)
      mesh.normals[v] = V3f(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
  }
  if (flags & kHasTexcoords) {
    const std::vector<float> uvs = read_reals(in, vertices, 2, doubles);
    mesh.uvs.resize(vertices);
    for (std::size_t v = 0; v < vertices; ++v) mesh.uvs[v] = V2f(uvs[2 * v], uvs[2 * v + 1]);
  }
  if (flags & kHasColors) read_reals(in, vertices, 3, doubles);  // vertex colours: not used
  mesh.indices.resize(triangles * 3);
  in.read(mesh.indices.data(), mesh.indices.size() * sizeof(std::uint32_t));
  for (std::uint32_t index : mesh.indices)
    if (index >= vertices) error(fmt::format("a triangle names vertex {} of {}", index, vertices));
  for (const V3f& p : mesh.positions)
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      error("a vertex position is not finite");
  if (face_normals) *face_normals = (flags & kFaceNormals) != 0;
  return mesh;
}

}  // namespace darkroom
