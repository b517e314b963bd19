// Loading a Mitsuba scene file (torrey's 0.6 dialect, Mitsuba 0.5/0.6 or 3) into the renderer's
// scene model.
#pragma once

#include <map>
#include <string>

#include "renderer/scene.h"
#include "renderer/scene/legacy_dialect.h"

namespace darkroom {

// Reads path (and its includes, meshes, textures). defines are render's -D name=value.
// Approximations land in Scene::warnings as "file:line: ..."; anything without an honest
// mapping, malformed XML, missing files and bad numbers are a UserError "file:line: reason".
// root: see read_scene_xml (xml_document.h); empty = no confinement.
// dialect: how files of version below 2 are read (legacy_dialect.h: torrey's models or Mitsuba
// 0.5/0.6's, by the scene's marks unless given).
Scene load_scene(const std::string& path, const std::map<std::string, std::string>& defines = {},
                 const std::string& root = {}, LegacyDialect dialect = LegacyDialect::Auto);

}  // namespace darkroom
