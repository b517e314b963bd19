add_subdirectory(merge)

# The renderer library's tests: analytic (furnaces, direct lighting, BSDF properties), parser
# errors, determinism and partial-render equality; all in memory except the CLI ones.
darkroom_add_gtest(renderer_test LABELS unit
  SOURCES
    bsdf_test.cpp
    furnace_test.cpp
    direct_lighting_test.cpp
    light_sampling_test.cpp
    determinism_test.cpp
    parser_test.cpp
    shared_scenes_test.cpp
    render_test_util.cpp
    tonemap_render_test.cpp
    fuzz_regression_test.cpp
    perlin_noise_test.cpp
    distribution_test.cpp
    envmap_test.cpp
    texture_test.cpp
    bsdf_mitsuba_test.cpp
    bsdf_principled_test.cpp
    bsdf_parser_test.cpp
    mitsuba3_xml_test.cpp
    direct_integrator_test.cpp
    shapes_test.cpp
    ply_loader_test.cpp
    mesh_files_test.cpp
    instance_test.cpp
    sampler_test.cpp
    compare_test.cpp
    shading_frame_test.cpp
    bump_normal_map_test.cpp
    mesh_attribute_test.cpp
    mitsuba3_scene_test.cpp
    sun_floor_test.cpp
    radiance_experiment_test.cpp
    orthographic_test.cpp
    projector_test.cpp
    affine_shapes_test.cpp
    sdf_grid_test.cpp
    legacy_dialect_test.cpp
    textured_emitter_test.cpp
    pixel_filter_test.cpp
  LIBS darkroom_renderer darkroom_tonemap darkroom_merge ZLIB::ZLIB)

# End-to-end: the render executable, its options, the file it writes.
darkroom_add_gtest(renderer_cli_test LABELS cli
  SOURCES render_cli_test.cpp render_test_util.cpp
  LIBS darkroom_renderer)
add_dependencies(renderer_cli_test render exrmerge)

# Long checks: more samples for tighter bounds, full-size shared scenes.
darkroom_add_gtest(renderer_slow_test LABELS slow
  SOURCES slow_test.cpp render_test_util.cpp
  LIBS darkroom_renderer)

# Mitsuba 3's own render-test suite (tools/mitsuba_suite.sh, minutes) on the copy of
# mitsuba-data the environment's MITSUBA_DATA_DIR names; skipped without one. Not in the default
# run (label slow): ctest --test-dir build -L mitsuba.
add_test(NAME mitsuba_suite
  COMMAND ${PROJECT_SOURCE_DIR}/tools/mitsuba_suite.sh --bin ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
          --outdir ${CMAKE_BINARY_DIR}/mitsuba_suite)
set_tests_properties(mitsuba_suite PROPERTIES LABELS "mitsuba;slow" SKIP_RETURN_CODE 77)
