// Runtime CPU dispatch for pixel kernels. Release builds are portable (x86-64 baseline, SSE2);
// a kernel marked DARKROOM_PIXEL_KERNEL is compiled three times, for that baseline, for x86-64-v3
// (AVX2 + FMA, every x86 server and desktop since ~2015) and for x86-64-v4 (AVX-512: recent
// servers, ours included), and the loader picks the best clone the CPU runs (GCC function
// multiversioning, an ifunc). Why v4 too: its 32 vector registers keep the operators' polynomial
// chains out of memory — Drago's per-pixel ratio measured 4.2 ns per pixel in the v3 clone and
// 2.2 ns in the v4 clone on one thread of our VMs. Mark the function that holds the pixel loops —
// a row-range kernel called from inside parallel_for_rows — not the scheduling lambda around it:
// a lambda is a function of its own and keeps the baseline target. Inline helpers it calls
// (fast_math.h, luminance_of) are compiled into each clone.
//
// The libraries holding kernels compile with -ffp-contract=off: without FMA contraction every
// IEEE operation rounds the same way in every clone, so results are bit-identical on every CPU.
// Only libm calls inside a kernel could differ (glibc picks its own FMA variants): kernels use
// fast_math.h instead.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(DARKROOM_NATIVE)
#define DARKROOM_PIXEL_KERNEL [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define DARKROOM_PIXEL_KERNEL
#endif

// GCC's __builtin_shuffle (the vector-extension permute of tonemap's kernels) for clang, which
// has only __builtin_shufflevector with constant indices. Only the fuzz build compiles with clang
// (tests/fuzz/); GCC builds keep the builtin. Element by element, with GCC's rule that mask
// values count into a (and then b) modulo their total length.
#if defined(__clang__)
namespace darkroom::simd_detail {
template <typename V, typename I>
[[gnu::always_inline]] inline V shuffle(V a, V b, I mask) {
  constexpr int n = sizeof(V) / sizeof(a[0]);
  V r;
  for (int i = 0; i < n; ++i) {
    const int m = int(mask[i]) & (2 * n - 1);
    r[i] = m < n ? a[m] : b[m - n];
  }
  return r;
}
template <typename V, typename I>
[[gnu::always_inline]] inline V shuffle(V a, I mask) {
  return shuffle(a, a, mask);
}
}  // namespace darkroom::simd_detail
#define __builtin_shuffle(...) ::darkroom::simd_detail::shuffle(__VA_ARGS__)
#endif
