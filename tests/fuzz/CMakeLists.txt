# libFuzzer targets, one per parser family (tools/fuzz.sh builds and runs them). Only with
# -DDARKROOM_FUZZ=ON and clang (preset fuzz): the preset compiles every library with
# -fsanitize=fuzzer-no-link,address,undefined, so coverage reaches into our code, and these
# executables add libFuzzer's main with -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DARKROOM_FUZZ needs clang++ (libFuzzer); use: cmake --preset fuzz")
endif()

add_custom_target(darkroom_fuzzers)
add_dependencies(darkroom_fuzzers darkroom_oiio)  # image reading loads it at run time

function(darkroom_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE darkroom_warnings ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(darkroom_fuzzers ${name})
endfunction()

darkroom_add_fuzzer(fuzz_tonemap_options darkroom_tonemap darkroom_common)
darkroom_add_fuzzer(fuzz_image_read darkroom_common)
darkroom_add_fuzzer(fuzz_exr_part darkroom_merge darkroom_common)
if(DARKROOM_BUILD_RENDERER)
  darkroom_add_fuzzer(fuzz_scene darkroom_renderer)
  darkroom_add_fuzzer(fuzz_ply darkroom_renderer)
  darkroom_add_fuzzer(fuzz_obj darkroom_renderer)
  darkroom_add_fuzzer(fuzz_serialized darkroom_renderer)
endif()
