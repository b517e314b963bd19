include(GoogleTest)

# Shared test helpers: a fresh temporary folder per test, and where ../shared is.
add_library(darkroom_test_support STATIC support/test_support.cpp)
target_include_directories(darkroom_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(darkroom_test_support PUBLIC
  DARKROOM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DARKROOM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  DARKROOM_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
target_link_libraries(darkroom_test_support PUBLIC darkroom_common GTest::gtest fmt::fmt PRIVATE darkroom_warnings)
add_dependencies(darkroom_test_support darkroom_oiio)  # loaded at run time, not linked

# darkroom_add_gtest(NAME LABELS unit|cli|slow... SOURCES a.cpp... LIBS lib...)
# One binary per library; every test case becomes a ctest test carrying the labels.
function(darkroom_add_gtest name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(${name} PRIVATE darkroom_test_support GTest::gtest_main darkroom_warnings ${ARG_LIBS})
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(common)
add_subdirectory(tonemap)
add_subdirectory(docs)
if(DARKROOM_BUILD_RENDERER)
  add_subdirectory(renderer)
  add_subdirectory(denoise)
  add_subdirectory(cluster)
endif()
