// darkroom-submit's plan: a render of samples [0, total) split into contiguous sample ranges, one
// partial render (task) each, written to a folder that also receives the parts. Everything a task,
// the merge or a later --resume needs is in that folder, so any machine that mounts it can run
// them.
//
//   DIR/plan              what to render: scene, -D values, total, parts, seed, scene hash, output,
//                         the programs, extra render options (text, "key value" lines)
//   DIR/round-K.ranges    the ranges submitted by round K (1 = the first submission, then one per
//                         --resume): line i = "begin end" of array task i
//   DIR/part_B-E.exr      the part of range [B, E) (it may hold fewer samples: a time limit or
//                         signal stopped it; the header says which)
//   DIR/slurm-jobs        "round array-job merge-job" per Slurm submission
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/partial_render.h"

namespace darkroom::submit {

struct Plan {
  std::string scene;                 // absolute path
  std::vector<std::string> defines;  // render's -D name=value, in order
  std::int64_t total = 0;            // samples per pixel in all: the plan covers [0, total)
  int parts = 0;                     // ranges of the first round
  std::uint32_t seed = 0;
  std::string scene_hash;                        // when planned (render's darkroom:sceneHash)
  std::string output;                            // merged image, absolute
  std::string render_program, exrmerge_program;  // absolute
  std::vector<std::string>
      render_args;  // extra render options (--checkpoint 30, ...), one token each

  // Samples per part of the first round, rounded up: the largest range a round submits.
  std::int64_t max_part_samples() const { return (total + parts - 1) / parts; }
};

// `parts` contiguous ranges covering `whole`, as even as integers allow (the first ones one
// sample larger). UserError unless 1 <= parts <= whole.count().
std::vector<SampleRange> split_evenly(SampleRange whole, std::int64_t parts);

// What has to be rendered so that `done` (disjoint ranges) covers [0, total): the holes, each cut
// by split_evenly into pieces of at most max_samples.
std::vector<SampleRange> missing_ranges(std::int64_t total, std::vector<SampleRange> done,
                                        std::int64_t max_samples);

// "part_0128-0256.exr": zero-padded to the digits of total so that names sort by range.
std::string part_file_name(const Plan& plan, SampleRange range);
// The range in a name part_file_name made; false for any other name.
bool parse_part_file_name(const std::string& name, SampleRange& range);

// Files of DIR (each written atomically: temporary file, then rename). UserErrors name the file.
void write_plan(const std::string& dir, const Plan& plan);
Plan read_plan(const std::string& dir);
bool has_plan(const std::string& dir);

void write_round(const std::string& dir, int round, const std::vector<SampleRange>& ranges);
std::vector<SampleRange> read_round(const std::string& dir, int round);
int latest_round(const std::string& dir);  // 0 when none yet
std::string round_file(const std::string& dir, int round);

// Writes `text` to path through a temporary file beside it; `executable` sets mode 0755.
void write_text_file(const std::string& path, const std::string& text, bool executable = false);

}  // namespace darkroom::submit
