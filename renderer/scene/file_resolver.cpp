// Where the files a scene names are found (Mitsuba's file resolver), and the confinement of
// untrusted scenes to a folder.
#include <fmt/format.h>

#include <filesystem>

#include "renderer/scene/xml_document.h"

namespace darkroom {

namespace fs = std::filesystem;

void check_inside_root(const std::string& root, const std::string& file, const Location& where) {
  if (root.empty()) return;
  const fs::path relative = fs::absolute(file).lexically_normal().lexically_relative(
      fs::absolute(root).lexically_normal());
  if (relative.empty() || *relative.begin() == "..")
    fail_at(where, fmt::format("'{}' is outside the scene's folder", file));
}

std::string resolve_scene_path(const std::string& filename, const Location& written_at,
                               const std::string& scene_file,
                               const std::vector<std::string>& search_folders,
                               const std::string& root, bool include) {
  const fs::path name(filename);
  std::vector<fs::path> candidates;
  if (name.is_absolute()) {
    candidates.push_back(name);
  } else {
    const fs::path beside_writer = fs::path(written_at.file).parent_path() / name;
    if (include) candidates.push_back(beside_writer);
    for (auto folder = search_folders.rbegin(); folder != search_folders.rend(); ++folder)
      candidates.push_back(fs::path(*folder) / name);
    candidates.push_back(fs::path(scene_file).parent_path() / name);
    // An untrusted scene (a confinement root) never reads where the program happens to run.
    if (root.empty()) candidates.push_back(name);
    candidates.push_back(beside_writer);
  }
  std::string chosen = candidates.front().lexically_normal().string();
  for (const fs::path& candidate : candidates) {
    std::error_code ignored;
    if (fs::exists(candidate, ignored)) {
      chosen = candidate.lexically_normal().string();
      break;
    }
  }
  check_inside_root(root, chosen, written_at);
  return chosen;
}

}  // namespace darkroom
