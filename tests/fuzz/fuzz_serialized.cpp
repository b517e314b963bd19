// Our reader of Mitsuba's .serialized meshes (renderer/shape/serialized_loader.cpp): headers,
// the end-of-file table, zlib streams and the counts they claim, for the first and a later mesh.
#include "common/error.h"
#include "renderer/shape/mesh_io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  const std::string path =
      fuzz::write_file("mesh.serialized", {reinterpret_cast<const char*>(data), size});
  for (std::int64_t index : {0, 1}) {
    try {
      load_serialized(path, index, Location{"fuzz.xml", 1});
    } catch (const UserError&) {
    }
  }
  return 0;
}
