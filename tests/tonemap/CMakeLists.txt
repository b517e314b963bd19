# tests of tonemap/: see tests/CMakeLists.txt for the helpers
darkroom_add_gtest(tonemap_unit_test LABELS unit
  SOURCES
    luminance_test.cpp
    display_compare_test.cpp
    bad_pixels_test.cpp
    reinhard_global_test.cpp
    drago_test.cpp
    display_encoding_test.cpp
    scale_consistency_test.cpp
    operator_test.cpp
    fast_math_test.cpp
    noise_gain_test.cpp
    noise_bands_test.cpp
    edge_rim_test.cpp
    tmqi_test.cpp
    view_transform_test.cpp
    contact_sheet_test.cpp
  LIBS darkroom_tonemap)

# The CLI's in-memory pipeline on the shared photographs, and the executable end to end.
darkroom_add_gtest(tonemap_pipeline_test LABELS unit SOURCES pipeline_test.cpp LIBS darkroom_tonemap)
darkroom_add_gtest(tonemap_cli_test LABELS cli SOURCES cli_test.cpp quality_cli_test.cpp LIBS darkroom_tonemap)
add_dependencies(tonemap_cli_test tonemap)

# Reinhard 2002 local operator and the Gaussian blur it runs on (exact and fast paths).
darkroom_add_gtest(tonemap_local_reinhard_test LABELS unit
  SOURCES reinhard_local_test.cpp reinhard_local_selection_test.cpp gaussian_blur_test.cpp
  LIBS darkroom_tonemap)

# Durand & Dorsey 2002 and its bilateral filters (exact and grid). The slow binary holds the fast
# path against the exact one on every shared photograph (256x256 crops); the unit one on a few.
darkroom_add_gtest(tonemap_durand_test LABELS unit
  SOURCES durand_test.cpp durand_noise_test.cpp bilateral_test.cpp bilateral_accuracy_test.cpp
  LIBS darkroom_tonemap)
darkroom_add_gtest(tonemap_durand_slow_test LABELS slow SOURCES bilateral_accuracy_test.cpp LIBS darkroom_tonemap)
target_compile_definitions(tonemap_durand_slow_test PRIVATE DARKROOM_DURAND_ALL_PHOTOS)
