// Our PLY reader (renderer/shape/ply_loader.cpp): header, ascii and both binary encodings,
// list properties, face indices.
#include "common/error.h"
#include "renderer/shape/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  const std::string path =
      fuzz::write_file("mesh.ply", {reinterpret_cast<const char*>(data), size});
  try {
    load_ply(path, Location{"fuzz.xml", 1});
  } catch (const UserError&) {
  }
  return 0;
}
