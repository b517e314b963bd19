// Reading parts from disk: every channel, with the file's names, and its Darkroom header; and
// the loop of exrmerge (and denoise) over its input files.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "common/error.h"
#include "common/image_io.h"
#include "renderer/merge/merge.h"

namespace darkroom {

MergePart load_part(const std::string& path) {
  ReadOptions options;
  options.all_channels = true;
  MergePart part;
  part.image = read_image(path, options);  // its UserError names the file
  part.header = read_part_header(path, part.image);
  return part;
}

bool has_exr_extension(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".exr";
}

void check_input_files(const std::vector<std::string>& inputs, const std::string& output) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (same_file(output, inputs[i]))
      fail("-o {}: refusing to write the output over the input {}", output, inputs[i]);
    for (std::size_t j = 0; j < i; ++j)
      if (same_file(inputs[i], inputs[j]))
        fail("{} and {} are the same file: its samples would count twice", inputs[j], inputs[i]);
  }
}

std::size_t add_part_files(MergeAccumulator& accumulator, const std::vector<std::string>& inputs,
                           BadPartPolicy policy,
                           const std::function<void(const std::string&)>& warn,
                           const std::function<void(MergePart&&)>& keep) {
  std::size_t skipped = 0;
  for (const std::string& path : inputs) {
    MergePart part;
    try {
      part = load_part(path);
    } catch (const std::exception& e) {
      // UserErrors already name the file; anything else from a decoder might not.
      std::string why = e.what();
      if (why.find(path) == std::string::npos) why = fmt::format("{}: {}", path, why);
      if (policy == BadPartPolicy::Fail)
        fail("bad part: {} (--on-bad-part skip leaves it out)", why);
      warn(fmt::format("skipping bad part: {}", why));
      ++skipped;
      continue;
    }
    accumulator.add(part);  // refusals (layout, scene, overlap) are errors whatever the policy
    if (keep) keep(std::move(part));
  }
  if (accumulator.part_count() == 0) fail("nothing to merge: all {} parts were skipped", skipped);
  return skipped;
}

}  // namespace darkroom
