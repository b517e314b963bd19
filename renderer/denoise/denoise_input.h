// What denoise reads: partial renders, checked and merged by exrmerge's own code (merge.h) with
// exrmerge's refusals and messages, then split into two halves of the samples; or one merged
// file, whose moment2 channels then stand for the noise.
//
// The halves: parts sorted by their first sample index, the first half being the prefix of
// parts whose sample count comes closest to half of all samples (a Sobol sequence's first and
// second half are each well stratified: renderer/sampler.h). Parts of exactly two seeds (merged
// with --force and --allow-overlap) are split by seed instead: two independent renders.
// Each half is merged on its own with the same code; the whole merge is the raw image and the
// output's header.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "renderer/merge/merge.h"

namespace darkroom::denoise {

struct InputOptions {
  MergeOptions merge;  // exrmerge's --force, --allow-overlap, --allow-gaps
  BadPartPolicy on_bad_part = BadPartPolicy::Fail;
};

struct Half {
  std::vector<std::string> parts;  // file names, in merge order
  std::int64_t samples = 0;
  std::vector<SampleRange> ranges;  // coalesced
  Image image;                      // the half's merge (R, G, B, moment2.*, AOVs, sampleCount...)
};

struct DenoiseInput {
  MergeResult merged;  // every sample: the raw image, its report and the output's header
  std::optional<std::array<Half, 2>> halves;  // two parts or more
  bool split_by_seed = false;
};

// Loads and checks the files (exrmerge's loop, add_part_files) and splits them. `warn` receives
// exrmerge's warnings (skipped parts, then the merge's own) as they arise. UserError for every
// refusal: the merge's, and one part that is not a merged file (denoise needs two halves).
DenoiseInput load_denoise_input(const std::vector<std::string>& paths, const InputOptions& options,
                                const std::function<void(const std::string&)>& warn);

// The same from parts in memory (the tests'), in the order given.
DenoiseInput prepare_denoise_input(std::vector<MergePart> parts, const InputOptions& options,
                                   const std::function<void(const std::string&)>& warn);

// The split: for each part (by index into `headers`), 0 for the first half or 1 for the second.
// Empty when the parts cannot form two halves holding samples each.
std::vector<int> split_into_halves(const std::vector<PartHeader>& headers, bool* by_seed = nullptr);

}  // namespace darkroom::denoise
