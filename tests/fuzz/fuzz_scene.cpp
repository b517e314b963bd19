// The scene loader (renderer/scene/): XML, <default>/$name, <include>, <ref>, every value element
// and transform, numbers, and the builder's objects with the meshes they name.
// Input: one or more files. The first is scene.xml; each line "--- NAME" starts the next file,
// called NAME (letters, digits, '_', '-', '.'; others are dropped), so includes, OBJ and PLY
// meshes can be fuzzed together with the XML that names them. Everything is read with
// load_scene's root set to the input's folder: no input can make the loader read other files.
#include <string>
#include <string_view>

#include "common/error.h"
#include "renderer/scene/scene_parser.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

bool good_name(std::string_view name) {
  if (name.empty() || name.size() > 32 || name.front() == '.') return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  fuzz::clear_work_dir();
  std::string_view input(reinterpret_cast<const char*>(data), size);
  std::string name = "scene.xml";
  while (true) {
    std::size_t next = input.find("\n--- ");
    std::string_view body = input.substr(0, next);
    if (good_name(name)) fuzz::write_file(name, body);
    if (next == std::string_view::npos) break;
    input.remove_prefix(next + 5);
    std::size_t eol = input.find('\n');
    name = std::string(input.substr(0, eol));
    input.remove_prefix(eol == std::string_view::npos ? input.size() : eol + 1);
  }
  try {
    load_scene(fuzz::work_dir() + "/scene.xml", {{"fuzz_define", "1"}}, fuzz::work_dir());
  } catch (const UserError&) {
    // Refusing bad input with a located message is the expected outcome.
  }
  return 0;
}
