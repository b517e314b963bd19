// A render's exact state on disk, beside its partial EXR, so that a task killed mid-render
// (SIGKILL, a node lost) resumes its sample range instead of restarting it: `render --checkpoint S`
// rewrites both every S seconds. The EXR's float means cannot give back the double sums, so the
// state keeps them raw: resuming from it is bit for bit the uninterrupted render.
//
// Format: two text lines, then the doubles (native little-endian x86-64 layout, the only one we
// build for): sum, sum2, then albedo and normal when the render has those AOVs, 3 per pixel.
//   darkroom render state 1
//   scene <hash> seed <s> offset <K> done <n> crop <x> <y> <w> <h> albedo <0|1> normal <0|1> depth <d>
//     sampler <sobol|independent> strategy <mis|bsdf|light>
#pragma once

#include <string>

#include "common/image.h"
#include "renderer/render.h"

namespace darkroom {

// What a state must match to be resumed by a render: the same scene (hash), seed, first sample,
// crop, AOVs, path depth, sampler and light strategy.
struct RenderStateKey {
  std::string scene_hash;
  std::uint32_t seed = 0;
  std::int64_t sample_offset = 0;
  Window crop;
  bool albedo = false, normal = false;
  int max_depth = -1;
  std::string sampler = "independent";  // sampler_name(): its samples differ from the other's
  std::string strategy = "mis";         // strategy_name(): another estimator, other samples
  bool operator==(const RenderStateKey&) const = default;
};

// Written to a temporary file beside `path` and renamed into place: a kill mid-write leaves the
// previous state whole. UserError naming the file on failure.
void write_render_state(const std::string& path, const RenderStateKey& key, const RenderState& state);
// The state in `path`; a UserError naming the file when it is malformed, truncated, or does not
// match `key` (another scene, seed, range start, crop, AOVs, depth, sampler or strategy).
RenderState read_render_state(const std::string& path, const RenderStateKey& key);

}  // namespace darkroom
