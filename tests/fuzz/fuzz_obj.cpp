// The OBJ path (renderer/shape/obj_loader.cpp): tinyobjloader's parse, then our index checks and
// the (position, normal, uv) vertex welding.
#include "common/error.h"
#include "renderer/shape/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  const std::string path =
      fuzz::write_file("mesh.obj", {reinterpret_cast<const char*>(data), size});
  try {
    load_obj(path, Location{"fuzz.xml", 1});
  } catch (const UserError&) {
  }
  return 0;
}
