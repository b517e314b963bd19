cmake_minimum_required(VERSION 3.25)
project(Darkroom VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DARKROOM_NATIVE "Compile for this machine's CPU (-march=native); off keeps binaries portable" OFF)
option(DARKROOM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DARKROOM_BUILD_RENDERER "Build render and exrmerge (needs Embree 3)" ON)
option(DARKROOM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; preset fuzz)" OFF)

# Executables land in build/bin/ whatever the preset (tests in build/tests/), the OpenImageIO
# module in build/lib/, where they all look for it at run time (common/image_codecs.cpp).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_package(PkgConfig REQUIRED)
# OpenImageIO's CMake config names OpenCV's include folder on Debian 12; pkg-config avoids it.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)  # the scene hash
find_package(OpenEXR 3 CONFIG REQUIRED)
find_package(Imath 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-turbo on Debian 12
find_package(Freetype REQUIRED)    # the contact sheet's text (tonemap/text_render.cpp)
find_package(Fontconfig REQUIRED)  # ... and where its font is

# Warnings for our own targets only (never directory-wide).
add_library(darkroom_warnings INTERFACE)
target_compile_options(darkroom_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(DARKROOM_NATIVE)
  # -march=native already targets this CPU: the kernels need no clones (common/simd.h).
  target_compile_options(darkroom_warnings INTERFACE -march=native)
  target_compile_definitions(darkroom_warnings INTERFACE DARKROOM_NATIVE)
endif()

add_subdirectory(common)
add_subdirectory(tonemap)
add_subdirectory(tools)
if(DARKROOM_BUILD_RENDERER)
  add_subdirectory(renderer)
endif()

if(DARKROOM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(DARKROOM_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
