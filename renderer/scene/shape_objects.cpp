// The geometry of Mitsuba's shapes from their XML objects: meshes (obj, ply, serialized),
// rectangle, cube, sphere, disk, cylinder, sdfgrid; and instances of shapegroups, which Embree traces as
// instances (embree_scene.cpp): a group's shapes are built once in the group's space, and each
// instance adds only its transform and one small record per member to Scene::shapes.
#include <cmath>

#include "common/error.h"
#include "renderer/scene/scene_builder.h"
#include "renderer/shape/mesh_io.h"

namespace darkroom {

namespace {

TriangleMesh rectangle_mesh() {
  TriangleMesh m;  // Mitsuba's rectangle: [-1, 1]^2 at z = 0, normal +z
  m.positions = {V3f(-1, -1, 0), V3f(1, -1, 0), V3f(1, 1, 0), V3f(-1, 1, 0)};
  m.normals = {V3f(0, 0, 1), V3f(0, 0, 1), V3f(0, 0, 1), V3f(0, 0, 1)};
  m.uvs = {V2f(0, 0), V2f(1, 0), V2f(1, 1), V2f(0, 1)};
  m.indices = {0, 1, 2, 0, 2, 3};
  return m;
}

TriangleMesh cube_mesh() {
  // Mitsuba 3's cube (src/shapes/cube.cpp): [-1, 1]^3, outward faces, each face's four corners
  // (signs of x, y, z) in the order that gives them uv (0, 1), (1, 1), (1, 0), (0, 0), and its
  // triangles (0, 1, 2) and (3, 0, 2). The uv orientation per face is what a texture shows.
  static const int kCorners[6][4][3] = {
      {{1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, {-1, -1, -1}},  // -y
      {{1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}},      // +y
      {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}},      // +x
      {{1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}},      // +z
      {{-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1}},  // -x
      {{1, 1, -1}, {1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}},  // -z
  };
  static const V2f kUv[4] = {V2f(0, 1), V2f(1, 1), V2f(1, 0), V2f(0, 0)};
  TriangleMesh m;
  for (const auto& face : kCorners) {
    const auto base = std::uint32_t(m.positions.size());
    V3f corners[4];
    for (int k = 0; k < 4; ++k) corners[k] = V3f(float(face[k][0]), float(face[k][1]), float(face[k][2]));
    const V3f n = normalize(cross(corners[1] - corners[0], corners[2] - corners[0]));
    for (int k = 0; k < 4; ++k) {
      m.positions.push_back(corners[k]);
      m.normals.push_back(n);
      m.uvs.push_back(kUv[k]);
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base + 3, base, base + 2});
  }
  return m;
}

void transform_mesh(TriangleMesh& mesh, const M44f& m) {
  for (V3f& p : mesh.positions) p = transform_point(m, p);
  for (V3f& n : mesh.normals) n = transform_normal(m, n);
  // A mirroring transform turns counter-clockwise into clockwise: keep the front side.
  if (m.determinant() < 0)
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
      std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
}

// Vertex normals for a mesh file without them, as Mitsuba 3 computes them: each face's normal
// weighted by its angle at the vertex (Thürmer and Wüthrich 1998, "Computing Vertex Normals
// from Polygonal Facets").
void compute_vertex_normals(TriangleMesh& mesh) {
  std::vector<V3f> sum(mesh.positions.size(), V3f(0));
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t* idx = &mesh.indices[t];
    const V3f face = cross(mesh.positions[idx[1]] - mesh.positions[idx[0]],
                           mesh.positions[idx[2]] - mesh.positions[idx[0]]);
    if (!(face.length() > 0)) continue;
    const V3f n = normalize(face);
    for (int k = 0; k < 3; ++k) {
      const V3f e1 = mesh.positions[idx[(k + 1) % 3]] - mesh.positions[idx[k]],
                e2 = mesh.positions[idx[(k + 2) % 3]] - mesh.positions[idx[k]];
      const float l1 = e1.length(), l2 = e2.length();
      if (!(l1 > 0 && l2 > 0)) continue;
      const float angle = std::acos(std::clamp(dot(e1, e2) / (l1 * l2), -1.0f, 1.0f));
      sum[idx[k]] += n * angle;
    }
  }
  mesh.normals.resize(sum.size());
  for (std::size_t v = 0; v < sum.size(); ++v)
    mesh.normals[v] = sum[v].length() > 0 ? normalize(sum[v]) : V3f(0);
}

// The common scale of a transform that only rotates, mirrors, translates and scales
// uniformly; a located UserError otherwise (Mitsuba's spheres need this).
float similarity_scale(const SceneObject& o, const M44f& m) {
  const V3f x = transform_vector(m, V3f(1, 0, 0)), y = transform_vector(m, V3f(0, 1, 0)),
            z = transform_vector(m, V3f(0, 0, 1));
  const float scale = x.length();
  const float tolerance = 1e-4f * scale;
  if (std::fabs(y.length() - scale) > tolerance || std::fabs(z.length() - scale) > tolerance ||
      std::fabs(dot(x, y)) > tolerance * scale || std::fabs(dot(y, z)) > tolerance * scale ||
      std::fabs(dot(x, z)) > tolerance * scale || !(scale > 0))
    fail_at(o.where, fmt::format("a {}'s to_world may only rotate, translate and scale "
                                 "uniformly", o.type));
  return scale;
}

TriangleMesh load_mesh_file(BuildContext& ctx, SceneObject& o) {
  Property* p = o.find("filename");
  if (!p) fail_at(o.where, fmt::format("shape '{}' needs a 'filename'", o.type));
  const std::string path = resolve_file(ctx, *p, o.get_string("filename", ""));
  bool file_face_normals = false;
  const std::int64_t shape_index = o.type == "serialized" ? o.get_integer("shape_index", 0) : 0;
  TriangleMesh mesh = read_mesh_file(ctx, o, path, shape_index, p->where, file_face_normals);
  ctx.referenced_files.push_back(path);
  // Mitsuba flips OBJ texture coordinates by default (flip_tex_coords = true).
  if (o.type == "obj" && o.get_boolean("flip_tex_coords", true))
    for (V2f& uv : mesh.uvs) uv.y = 1 - uv.y;
  if (o.get_boolean("face_normals", file_face_normals)) {
    mesh.normals.clear();
  } else if (mesh.normals.empty() && o.mitsuba3) {
    // Mitsuba 3 shades a mesh without normals smoothly; 0.6 files keep torrey's flat shading.
    compute_vertex_normals(mesh);
  }
  if (mesh.triangle_count() == 0)
    ctx.scene.warnings.push_back(fmt::format("{}: mesh '{}' has no triangles: the shape is left out",
                                             p->where.str(), path));
  return mesh;
}

}  // namespace

ShapeGeometry build_geometry(BuildContext& ctx, SceneObject& o, const M44f& to_world,
                             bool& empty) {
  if (o.type == "obj" || o.type == "ply" || o.type == "serialized") {
    TriangleMesh mesh = load_mesh_file(ctx, o);
    transform_mesh(mesh, to_world);
    empty = mesh.triangle_count() == 0;
    return mesh;
  }
  if (o.type == "rectangle" || o.type == "cube") {
    TriangleMesh mesh = o.type == "rectangle" ? rectangle_mesh() : cube_mesh();
    // Analytic flat faces: face_normals changes nothing (read so it is not reported).
    o.get_boolean("face_normals", false);
    transform_mesh(mesh, to_world);
    return mesh;
  }
  if (o.type == "sphere") {
    Sphere s;
    s.center = o.get_point("center", V3f(0, 0, 0));
    s.radius = float(o.get_float("radius", 1));
    const float scale = similarity_scale(o, to_world);
    s.center = transform_point(to_world, s.center);
    s.radius *= scale;
    s.axis_x = normalize(transform_vector(to_world, V3f(1, 0, 0)));
    s.axis_y = normalize(transform_vector(to_world, V3f(0, 1, 0)));
    s.axis_z = normalize(transform_vector(to_world, V3f(0, 0, 1)));
    if (!(s.radius > 0)) fail_at(o.where, "sphere radius must be positive");
    return s;
  }
  if (o.type == "disk") {
    // Any affine to_world, as Mitsuba 3 allows: an ellipse unless a similarity.
    std::optional<Disk> disk = make_disk(to_world);
    if (!disk) fail_at(o.where, "a disk's to_world must be invertible");
    return *disk;
  }
  if (o.type == "cylinder") {
    // Any affine to_world, as Mitsuba 3 allows (it warns on shear and on unequal x and y
    // scales; the tube is then elliptic or oblique, and traced as such here).
    const V3f p0 = o.get_point("p0", V3f(0, 0, 0)), p1 = o.get_point("p1", V3f(0, 0, 1));
    const float radius = float(o.get_float("radius", 1));
    std::optional<Cylinder> c = make_cylinder(p0, p1, radius, to_world);
    if (!c) fail_at(o.where, "a cylinder needs p0 != p1, a positive radius and an invertible to_world");
    return *c;
  }
  if (o.type == "sdfgrid") {
    // Mitsuba 3's SDF grid from its .vol file; any invertible affine to_world (Mitsuba warns on
    // rotations, which an instance should carry, but traces them).
    Property* p = o.find("filename");
    if (!p) fail_at(o.where, "shape 'sdfgrid' needs a 'filename' (a .vol grid)");
    const std::string path = resolve_file(ctx, *p, o.get_string("filename", ""));
    std::string error;
    std::optional<SdfGridData> data = read_sdf_grid_file(path, error);
    if (!data) fail_at(p->where, error);
    ctx.referenced_files.push_back(path);
    const std::string normals = o.get_string("normals", "smooth");
    if (normals != "smooth" && normals != "analytic")
      fail_at(o.where, fmt::format("sdfgrid normals '{}' is not smooth or analytic", normals));
    if (to_world.determinant() == 0) fail_at(o.where, "an sdfgrid's to_world must be invertible");
    SdfGrid sdf;
    sdf.grid = std::make_shared<const SdfGridData>(std::move(*data));
    sdf.to_world = to_world;
    sdf.to_object = to_world.inverse();
    sdf.smooth_normals = normals == "smooth";
    return sdf;
  }
  fail_at(o.where, fmt::format("shape type '{}' is not supported (obj, ply, serialized, sphere, "
                               "rectangle, cube, disk, cylinder, sdfgrid, shapegroup, instance)",
                               o.type));
}

namespace {

// A shapegroup's shapes in its own space, built the first time an instance names it.
int build_group(BuildContext& ctx, SceneObject& group) {
  auto built = ctx.group_index.find(&group);
  if (built != ctx.group_index.end()) return built->second;
  ShapeGroup shapes;
  for (const ObjectChild& child : group.children) {
    child.looked_up = true;
    SceneObject& member = *child.object;
    if (member.tag != "shape")
      fail_at(member.where, fmt::format("<{}> inside a shapegroup is not supported", member.tag));
    if (member.type == "shapegroup" || member.type == "instance")
      fail_at(member.where, "shapegroups cannot nest (Mitsuba refuses it too)");
    if (!member.children_with("emitter").empty())
      fail_at(member.where, "a shape in a shapegroup cannot emit (Mitsuba refuses it too)");
    if (std::optional<Shape> shape = build_plain_shape(ctx, member))
      shapes.shapes.push_back(std::move(*shape));
  }
  group.report_unused(ctx.scene.warnings);
  const int index = int(ctx.scene.shape_groups.size());
  ctx.scene.shape_groups.push_back(std::move(shapes));
  ctx.group_index.emplace(&group, index);
  return index;
}

}  // namespace

void build_instance(BuildContext& ctx, SceneObject& o) {
  auto groups = o.children_with("shape");
  if (groups.size() != 1 || groups[0]->type != "shapegroup")
    fail_at(o.where, "an instance needs exactly one <ref> to a shapegroup");
  for (const ObjectChild& child : o.children)
    if (child.object->tag != "shape")
      fail_at(child.object->where, fmt::format("<{}> inside an instance is not supported (its "
                                               "shapegroup's shapes carry their BSDFs)",
                                               child.object->tag));
  Instance instance;
  instance.group = build_group(ctx, *groups[0]);
  instance.to_world = o.get_transform("to_world", M44f());
  if (instance.to_world.determinant() == 0)
    fail_at(o.where, "an instance's to_world must be invertible");
  instance.world_to_group = instance.to_world.inverse();
  instance.first_shape = int(ctx.scene.shapes.size());
  o.report_unused(ctx.scene.warnings);
  const std::vector<Shape>& members = ctx.scene.shape_groups[instance.group].shapes;
  if (members.empty()) return;
  const int index = int(ctx.scene.instances.size());
  for (std::size_t m = 0; m < members.size(); ++m) {
    Shape record;
    record.geometry = InstancedShape{index, int(m)};
    record.bsdf = members[m].bsdf;
    record.flip_normals = members[m].flip_normals;
    // World to the member's object space: out of the instance, then out of the member's own
    // to_world.
    record.world_to_object = instance.world_to_group * members[m].world_to_object;
    ctx.scene.shapes.push_back(std::move(record));
  }
  ctx.scene.instances.push_back(instance);
}

}  // namespace darkroom
