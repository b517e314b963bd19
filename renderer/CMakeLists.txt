# render and exrmerge. exrmerge lives in merge/ (it needs only common/, not Embree).
add_subdirectory(merge)
add_subdirectory(denoise)  # beside the merge code it reuses; needs no Embree either

find_package(embree 3 CONFIG REQUIRED)
find_package(pugixml CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)

# The renderer library: scene parsing, BSDFs, shapes, Embree, the path tracer. render_main.cpp
# (the program) only parses options and calls into it; the tests link it too.
add_library(darkroom_renderer
  color.cpp
  texture.cpp
  texture/perlin_noise.cpp
  texture/mesh_attribute.cpp
  camera.cpp
  pixel_filter.cpp
  sensor/orthographic.cpp
  bsdf/bsdf.cpp
  bsdf/diffuse.cpp
  bsdf/mirror.cpp
  bsdf/plastic.cpp
  bsdf/phong.cpp
  bsdf/blinn_phong.cpp
  bsdf/blinn_microfacet.cpp
  bsdf/fresnel.cpp
  bsdf/microfacet.cpp
  bsdf/ior.cpp
  bsdf/conductor_table.cpp
  bsdf/dielectric.cpp
  bsdf/thin_dielectric.cpp
  bsdf/rough_dielectric.cpp
  bsdf/conductor.cpp
  bsdf/rough_conductor.cpp
  bsdf/mitsuba_plastic.cpp
  bsdf/mitsuba_phong.cpp
  bsdf/rough_plastic.cpp
  bsdf/shading_frame.cpp
  bsdf/bump_map.cpp
  bsdf/normal_map.cpp
  bsdf/principled_lobes.cpp
  bsdf/principled.cpp
  bsdf/principled_thin.cpp
  bsdf/blend.cpp
  shape/triangle_mesh.cpp
  shape/sphere.cpp
  shape/disk.cpp
  shape/cylinder.cpp
  shape/sdf_grid.cpp
  shape/obj_loader.cpp
  shape/ply_loader.cpp
  shape/ply_attributes.cpp
  shape/serialized_loader.cpp
  scene/xml_document.cpp
  scene/xml_text.cpp
  scene/xml_colors.cpp
  scene/xml_transform.cpp
  scene/file_resolver.cpp
  scene/scene_object.cpp
  scene/scene_parser.cpp
  scene/legacy_dialect.cpp
  scene/scene_objects.cpp
  scene/texture_objects.cpp
  scene/scene_emitters.cpp
  emitter/envmap.cpp
  emitter/projector.cpp
  distribution_2d.cpp
  scene/bsdf_objects.cpp
  scene/shape_objects.cpp
  scene/mesh_files.cpp
  lights.cpp
  spherical_triangle.cpp
  embree_scene.cpp
  integrator.cpp
  direct_integrator.cpp
  sampler.cpp
  render.cpp
  render_state.cpp
  bench_embree.cpp
)
target_include_directories(darkroom_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(darkroom_renderer
  PUBLIC darkroom_common Imath::Imath TBB::tbb fmt::fmt
  PRIVATE darkroom_warnings embree pugixml::pugixml tinyobjloader::tinyobjloader
          ZLIB::ZLIB PkgConfig::XXHASH)
add_dependencies(darkroom_renderer darkroom_oiio)  # loaded at run time by image_io, not linked

add_executable(render render_main.cpp)
target_link_libraries(render PRIVATE darkroom_renderer darkroom_common CLI11::CLI11 darkroom_warnings)
