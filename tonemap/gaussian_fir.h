// What gaussian_blur.cpp and gaussian_fir.cpp share: the sampled taps, the border
// renormalisation (gaussian_blur.cpp), per-thread scratch, and the fast path's small-σ FIR
// (gaussian_fir.cpp). Internal to the blur; callers use gaussian_blur.h.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "common/parallel.h"

namespace darkroom::gaussian_detail {

// g(0..radius) of the sampled Gaussian, unnormalised (each pass renormalises).
std::vector<double> gaussian_taps(double sigma, int radius);
// 1 / Σ of the taps that fall inside [0, n) around each position: the renormalised border.
std::vector<double> inside_norm(int n, const std::vector<double>& taps);
// Scratch buffer `which` (0, 1, 2) of this thread (common/parallel.h), the blur's own.
struct BlurScratch {};
inline std::span<float> thread_buffer(int which, std::size_t n) { return thread_scratch<BlurScratch>(which, n); }

// The fast path below settings.direct_below_sigma: the direct float FIR (radius ceil(4σ)),
// renormalised at the borders, horizontal and vertical passes fused per strip of rows.
void fir_blur(std::span<const float> in, std::span<float> out, int width, int height, double sigma);

}  // namespace darkroom::gaussian_detail
