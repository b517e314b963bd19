// Mesh files: Wavefront OBJ through tinyobjloader, PLY through a small reader of our own (Debian
// 12 packages no PLY library). Errors are "file:line: reason" at the element that named the file.
#pragma once

#include <fmt/format.h>

#include <string>

#include "renderer/scene.h"
#include "renderer/scene/xml_document.h"

namespace darkroom {

TriangleMesh load_obj(const std::string& path, const Location& where);
TriangleMesh load_ply(const std::string& path, const Location& where);
// Mesh `shape_index` of a Mitsuba .serialized file (serialized_loader.cpp); face_normals, when
// given, is set to the file's face-normals flag.
TriangleMesh load_serialized(const std::string& path, std::int64_t shape_index,
                             const Location& where, bool* face_normals = nullptr);

}  // namespace darkroom
