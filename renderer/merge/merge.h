// Exact merge of partial-sample renders (common/partial_render.h): the per-pixel mean over the
// union of the parts' samples, each part weighted by its sample count, accumulated in double.
//
// Policies (see also exrmerge --help):
// - Non-finite values: a part whose pixel holds a NaN or infinity in any merged channel
//   contributes nothing to that pixel; the pixel's mean is taken over the other parts' samples,
//   the exclusions are counted per part and reported, and the output then carries a per-pixel
//   "sampleCount" channel so the estimate stays exact (and re-mergeable) where samples are
//   missing. A NaN never leaks into the merged image, and never silently.
// - Gaps between the merged sample ranges are an error unless allowed (then a warning): any
//   subset of sample indices is an unbiased estimate, but a missing part is usually a task that
//   died, and the merged image would silently hold fewer samples than asked for.
// - Header: the merged darkroom:* fields (common/partial_render.h, plus darkroom:inputHashes and
//   darkroom:unrangedSamples); any other attribute only when every part has the same value.
// - Plain EXRs (no darkroom:samples) count as one sample each whose index is unknown. Such
//   samples, and the repeats of an overlap merged with --allow-overlap, are counted in
//   darkroom:unrangedSamples, so darkroom:samples = sum of the ranges + unranged holds for
//   every merged file and it can be merged again.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/partial_render.h"

namespace darkroom {

inline constexpr const char* kStderrChannels[3] = {"stderr.R", "stderr.G", "stderr.B"};
// Per-pixel sample count, present only where it differs from darkroom:samples somewhere.
inline constexpr const char* kSampleCountChannel = "sampleCount";
inline constexpr const char* kUnrangedSamplesAttribute = "darkroom:unrangedSamples";
inline constexpr const char* kInputHashesAttribute = "darkroom:inputHashes";

enum class BadPartPolicy {
  Fail,  // an unreadable or inconsistent part fails the whole merge (default)
  Skip,  // it is left out with a warning naming it
};

struct MergeOptions {
  bool force = false;  // merge parts of different scenes (scene hash, max depth, sampler, strategy or seed)
  bool allow_overlap = false;  // merge parts whose sample ranges overlap
  bool allow_gaps = false;     // merge parts whose ranges leave holes (not one range [a, b))
};

// What the merge needs to know of one part besides its pixels.
struct PartHeader {
  std::string name;  // file name, for messages
  PartialRenderInfo info;
  bool plain = false;                 // no Darkroom attributes: merged as one sample
  std::int64_t unranged_samples = 0;  // samples with no known index (plain inputs, no ranges)
};

struct MergePart {
  PartHeader header;
  Image image;
};

struct PartSummary {
  PartHeader header;
  std::int64_t nonfinite_pixels = 0;  // pixels of this part excluded for NaN/infinity
};

struct MergeReport {
  std::vector<std::string> warnings;  // one line each, naming the files
  std::vector<PartSummary> parts;     // in merge order
  std::int64_t total_samples = 0;
  std::vector<SampleRange> ranges;          // sorted, coalesced
  std::vector<SampleRange> gaps;            // holes between the merged ranges
  std::int64_t nonfinite_pixels = 0;        // sum over parts
  std::int64_t pixels_without_samples = 0;  // every part excluded there: written as 0
  bool has_stderr = false;
  std::array<double, 3> mean_stderr{};     // over pixels with a defined standard error
  std::int64_t pixels_without_stderr = 0;  // fewer than 2 samples there: stderr = +inf
};

struct MergeResult {
  Image image;
  MergeReport report;
};

// ---- Checks (each throws a one-line UserError naming the files) ----

// Reads the part's attributes. UserError when they are malformed or inconsistent (a bad part).
PartHeader read_part_header(const std::string& name, const Image& image);
// Same data and display windows, and the same set of merged channels (stderr.* and sampleCount
// are derived, so they may differ).
void check_layout(const MergePart& reference, const MergePart& part);
// Same scene hash and max depth, unless force; returns true when they differ (for a warning).
bool check_same_scene(const PartHeader& reference, const PartHeader& part, bool force);
// Same sampler, light strategy and seed, unless force; returns true when they differ (for a
// warning). Samples of another seed or sampler are other random numbers: Sobol parts of two seeds
// are two scrambles, whose union is no longer one stratified sequence, nor the render of the whole
// range. Another strategy (render --strategy) is another estimator of the same mean: its samples
// are not those of the whole range either, and the merged noise is no one strategy's.
bool check_same_sampling(const PartHeader& reference, const PartHeader& part, bool force);
// part's ranges against every earlier part's; unless allow_overlap. Returns true on overlap.
bool check_no_overlap(const std::vector<PartHeader>& earlier, const PartHeader& part,
                      bool allow_overlap);

// Sorted, with overlapping or adjacent ranges joined.
std::vector<SampleRange> coalesce_ranges(std::vector<SampleRange> ranges);
// Holes between consecutive coalesced ranges.
std::vector<SampleRange> find_gaps(const std::vector<SampleRange>& coalesced);
// Channels that are averaged: all but the derived ones.
bool is_derived_channel(const std::string& name);

// ---- The merge ----

// Adds parts one at a time (so a caller can drop each image after adding it) into double
// accumulators; every check runs as the part is added, before any pixel is touched.
class MergeAccumulator {
 public:
  explicit MergeAccumulator(MergeOptions options) : options_(options) {}
  void add(const MergePart& part);
  std::size_t part_count() const { return report_.parts.size(); }
  // The merged image (float32 values, header per common/partial_render.h) and the report.
  // UserError when nothing was added or the parts hold no sample.
  MergeResult finish();

 private:
  MergeOptions options_;
  MergeReport report_;
  std::vector<PartHeader> headers_;
  MergePart reference_;  // first part, pixels dropped: layout and channel order of the output
  Attributes shared_attributes_;       // header attributes with the same value in every part so far
  std::vector<std::string> channels_;  // merged channels, in output order
  std::vector<double> sums_;           // per pixel and channel: sum of count * mean
  std::vector<double> counts_;         // per pixel: samples that contributed
};

MergeResult merge_parts(const std::vector<MergePart>& parts, const MergeOptions& options);

// ---- Files ----

// Reads every channel of path and its header. UserError naming the file when unreadable.
MergePart load_part(const std::string& path);

// Whether path ends in .exr (any case): the outputs that must stay float.
bool has_exr_extension(const std::string& path);

// An output that is one of the inputs, or an input given twice (its samples would count twice):
// a UserError naming them.
void check_input_files(const std::vector<std::string>& inputs, const std::string& output);

// exrmerge's loop over its inputs (denoise runs the same one): loads each file and adds it to
// `accumulator`. An unreadable or inconsistent part fails the whole run ("bad part: ...") or,
// under BadPartPolicy::Skip, is left out with a line to `warn`; the merge's refusals
// (layout, scene, overlap) fail whatever the policy. Each part added is then handed to `keep`,
// if set. UserError when every part was skipped. Returns how many were.
std::size_t add_part_files(MergeAccumulator& accumulator, const std::vector<std::string>& inputs,
                           BadPartPolicy policy,
                           const std::function<void(const std::string&)>& warn,
                           const std::function<void(MergePart&&)>& keep = {});

}  // namespace darkroom
