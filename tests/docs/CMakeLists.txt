# The docs/ reference pages against the programs' --help, and the links of every page.
darkroom_add_gtest(docs_test LABELS cli SOURCES docs_pages_test.cpp)
add_dependencies(docs_test tonemap)
if(DARKROOM_BUILD_RENDERER)
  target_compile_definitions(docs_test PRIVATE DARKROOM_WITH_RENDERER)
  add_dependencies(docs_test render exrmerge exrcompare darkroom-submit denoise)
endif()
