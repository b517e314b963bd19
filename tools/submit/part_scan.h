// Which parts of a plan's folder are valid, and which samples are still to render: what --resume
// submits, --status prints and the merge job merges.
//
// A part is valid when it reads whole (a truncated file fails), is a Darkroom partial render of
// the scene as it is now (same scene hash, which covers the XML, every file it references and the
// -D values) and the plan's seed, and holds one range inside the range its name gives. A part that
// stopped early (--time-limit, SIGTERM) is valid for the samples it holds: if a checkpoint state
// (PART.state) lies beside it, its range is rendered again and render continues from the state;
// otherwise the rest of its range becomes a new range. Valid parts that overlap an earlier one
// (by range start) are left out, so the selection is always mergeable.
#pragma once

#include <string>
#include <vector>

#include "tools/submit/submit_plan.h"

namespace darkroom::submit {

struct ScannedPart {
  std::string file;         // path in the plan folder
  SampleRange named;        // the range its name asks for
  SampleRange held{};       // the range its header says it holds (valid parts)
  std::string why_invalid;  // empty when valid
  bool has_state = false;   // a checkpoint state beside it: render can continue it
};

struct Coverage {
  std::vector<ScannedPart> valid;         // disjoint, sorted by range: what the merge takes
  std::vector<ScannedPart> invalid;       // with the reason
  std::vector<SampleRange> resume;        // ranges to render again from their checkpoint state
  std::vector<SampleRange> missing;       // holes, cut to at most the plan's part size
  std::vector<SampleRange> todo() const;  // resume + missing, sorted
  std::int64_t done_samples() const;
};

// Reads every part_*.exr of dir (fully: that is what finds a truncated file) against the plan and
// the scene's current hash.
Coverage scan_parts(const std::string& dir, const Plan& plan, const std::string& scene_hash);

}  // namespace darkroom::submit
