// exrmerge's reading of a part (renderer/merge/): every channel through OpenEXR, the Darkroom
// header (darkroom:samples, sampleRanges, seed, sceneHash, maxDepth, unrangedSamples), and the
// checks against another part: layout, same scene, overlapping ranges. The part is checked
// against itself (layout must agree, ranges overlap unless empty) and then merged with itself
// under --allow-overlap, which reads every pixel the header describes.
#include "common/error.h"
#include "renderer/merge/merge.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  const std::string path =
      fuzz::write_file("part.exr", {reinterpret_cast<const char*>(data), size});
  try {
    MergePart part = load_part(path);
    check_layout(part, part);
    check_same_scene(part.header, part.header, false);
    check_no_overlap({part.header}, part.header, true);
    MergeOptions options;
    options.allow_overlap = true;
    options.allow_gaps = true;
    MergeAccumulator merge(options);
    merge.add(part);
    merge.finish();
  } catch (const UserError&) {
  }
  return 0;
}
