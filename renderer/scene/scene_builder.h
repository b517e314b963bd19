// Internal to the scene parser: building BSDFs, textures and shapes from parsed XML objects.
#pragma once

#include <exception>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/scene.h"
#include "renderer/scene/legacy_dialect.h"
#include "renderer/scene/xml_document.h"

namespace darkroom {

// A mesh file read ahead (preload_mesh_files): the mesh, or the error reading it gave.
struct PreloadedMesh {
  std::string path;
  std::int64_t shape_index = 0;
  TriangleMesh mesh;
  bool face_normals = false;  // a .serialized file's own flag
  std::exception_ptr error;
};

struct BuildContext {
  Scene& scene;
  std::string root;                           // load_scene's confinement folder, or empty
  std::vector<std::string> referenced_files;  // meshes and textures, for the scene hash
  std::map<const SceneObject*, int> bsdf_index;
  std::map<std::string, BitmapTexture> bitmaps;
  std::string scene_file;                   // for resolve_file: Mitsuba's file resolver
  std::vector<std::string> search_folders;  // <path> folders, in document order
  // Shapegroups already built, as indices into Scene::shape_groups.
  std::map<const SceneObject*, int> group_index;
  // Mesh files read ahead, by the shape that names them.
  std::map<const SceneObject*, PreloadedMesh> preloaded_meshes;
  DialectChoice dialect;  // how the scene's 0.x files are read (legacy_dialect.h)
  // The mesh attributes the BSDF being built reads (mesh_attribute textures), and those of
  // each BSDF built, by index: its shapes must have them.
  std::vector<std::string> mesh_attribute_names;
  std::map<int, std::vector<std::string>> bsdf_mesh_attributes;
};

// A file name of a property, found as Mitsuba's file resolver finds it (resolve_scene_path: the
// <path> folders, the scene's folder, the working directory); a UserError when it leaves
// ctx.root (read_scene_xml).
std::string resolve_file(const BuildContext& ctx, const Property& where_written,
                         const std::string& filename);

// mesh_files.cpp: every mesh file the objects name, read in parallel into ctx.preloaded_meshes;
// then the mesh of a shape's file (type obj, ply or serialized), preloaded or read now.
void preload_mesh_files(BuildContext& ctx, const std::vector<std::shared_ptr<SceneObject>>& objects);
TriangleMesh read_mesh_file(BuildContext& ctx, const SceneObject& shape, const std::string& path,
                            std::int64_t shape_index, const Location& where, bool& face_normals);

// A BSDF with its wrappers, added to Scene::bsdfs once per object; its index.
int build_bsdf(BuildContext& ctx, SceneObject& object);
// The same, not added (a part of a blendbsdf).
Bsdf make_bsdf(BuildContext& ctx, SceneObject& object);
Texture build_texture(BuildContext& ctx, SceneObject& texture);
// A colour parameter that may also be a nested or referenced <texture name="...">.
Texture build_texture_parameter(BuildContext& ctx, SceneObject& owner, const std::string& name,
                                const Color& fallback);
// The same for a parameter Mitsuba reads as a scalar (the texture's eval_1), e.g. a roughness.
Texture build_scalar_texture_parameter(BuildContext& ctx, SceneObject& owner,
                                       const std::string& name, float fallback);
// A shape, or for an instance the records of its shapegroup's shapes, into ctx.scene.
void build_shape(BuildContext& ctx, SceneObject& object);
// A shape that is neither a shapegroup nor an instance, in the space its to_world leads to (the
// world, or a shapegroup's space); nullopt for a mesh file without triangles.
std::optional<Shape> build_plain_shape(BuildContext& ctx, SceneObject& object);
// shape_objects.cpp: the geometry of every shape type under to_world (empty: a mesh file
// without triangles), and instances: their shapegroup built once into Scene::shape_groups, a
// Scene::instances entry and one InstancedShape record per member.
ShapeGeometry build_geometry(BuildContext& ctx, SceneObject& object, const M44f& to_world,
                             bool& empty);
void build_instance(BuildContext& ctx, SceneObject& instance);
// Mitsuba's field of view of a perspective sensor or a projector (scene_parser.cpp): 'fov'
// along 'fov_axis' (x, y, diagonal, smaller, larger), or from 'focal_length' (a number or
// "<x>mm", default 50mm) on 36 x 24 mm film, along the diagonal.
struct FieldOfView {
  double degrees = 0;
  std::string axis;
};
FieldOfView read_fov(SceneObject& object);
// tan(half the field of view) along x and y for an image of this aspect (width / height).
void fov_tangents(const SceneObject& object, FieldOfView fov, double aspect, float& tan_half_x,
                  float& tan_half_y);
// A free-standing <emitter> (scene_emitters.cpp).
void build_emitter(BuildContext& ctx, SceneObject& object);

// Mitsuba's dielectric, thindielectric, roughdielectric, conductor, roughconductor, roughplastic,
// principled, principledthin, blendbsdf and (in Mitsuba 3 files) plastic (bsdf_objects.cpp);
// nullopt for any other type.
std::optional<BsdfModel> build_mitsuba_bsdf(BuildContext& ctx, SceneObject& object);
// An IOR parameter: a number, or one of Mitsuba's names (find_ior); fallback_name when absent.
double read_ior(SceneObject& object, const std::string& name, const std::string& fallback_name);

}  // namespace darkroom
