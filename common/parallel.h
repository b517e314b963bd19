// The one scheduling helper: pixel math is written per row range, TBB decides who runs it.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace darkroom {

// Calls fn(begin, end) over disjoint sub-ranges of [0, count) in parallel. The split depends on
// the work, not on the thread count, so per-range results (e.g. partial sums) are deterministic
// when combined in range order; use parallel_reduce_rows for that.
template <typename Fn>
void parallel_for_rows(int count, Fn&& fn, int grain = 8) {
  tbb::parallel_for(tbb::blocked_range<int>(0, count, grain),
                    [&](const tbb::blocked_range<int>& r) { fn(r.begin(), r.end()); },
                    tbb::simple_partitioner());
}

}  // namespace darkroom

#include <tbb/parallel_reduce.h>

namespace darkroom {

// Deterministic reduction over [0, count): fn(begin, end) -> T for each sub-range, combined with
// combine(T, T) in a fixed tree that does not depend on the thread count or scheduling, so
// floating-point sums are bit-identical from run to run and for any --threads.
template <typename T, typename Fn, typename Combine>
T parallel_reduce_rows(int count, T identity, Fn&& fn, Combine&& combine, int grain = 8) {
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<int>(0, count, grain), identity,
      [&](const tbb::blocked_range<int>& r, T acc) { return combine(acc, fn(r.begin(), r.end())); },
      combine, tbb::simple_partitioner());
}

}  // namespace darkroom

#include <cstddef>
#include <span>
#include <vector>

namespace darkroom {

// Scratch buffer `slot` (0 .. kSlots − 1) of the calling thread: at least n floats, contents
// unspecified, kept from call to call so that a task neither allocates nor page-faults. `Tag` (any
// type) gives each module slots of its own, so one module's buffers never alias another's.
template <typename Tag, int kSlots = 4>
std::span<float> thread_scratch(int slot, std::size_t n) {
  thread_local std::vector<float> buffers[kSlots];
  std::vector<float>& b = buffers[slot];
  if (b.size() < n) b.resize(n);
  return std::span<float>(b.data(), n);
}

}  // namespace darkroom
