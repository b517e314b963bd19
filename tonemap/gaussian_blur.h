// Gaussian blur of one float plane (width × height, row-major): an exact reference and a fast path.
//
// What is computed: the separable convolution with the *sampled* Gaussian
//   g(n) = exp(−n² / (2σ²)), n integer (pixels),
// with this border rule: the kernel is renormalised over the pixels inside the image,
//   out(x, y) = Σ_{(i,j) inside} g(x−i) g(y−j) in(i, j) / Σ_{(i,j) inside} g(x−i) g(y−j).
// Nothing is wrapped around or mirrored, so a bright object near one border does not reach the
// opposite border (the FFT ghost of Luminance HDR's issue #281). Because the image is a rectangle
// the denominator factorises, Nx(x)·Ny(y), so renormalising each 1-D pass is exactly the 2-D rule.
//
// Exact path (GaussianMethod::direct): direct 1-D sums over |n| <= ceil(5σ), accumulated in
// double (the truncated tail is 5.7e-7 of the kernel's mass). Slow for large σ; obviously right.
// Fast path (GaussianMethod::deriche): Deriche's 4th-order recursive Gaussian (R. Deriche 1993,
// "Recursively implementing the Gaussian and its derivatives", INRIA RR-1893), parallel form
// (causal + anti-causal, each two 2nd-order sections), O(1) per pixel whatever σ, in float. With
// zero initial state at both ends the parallel form is exactly zero padding; dividing by the
// same filter's response to a row of ones gives the renormalised border above. Below
// `direct_below_sigma` the fast path uses a direct float FIR truncated at ceil(4σ) instead (tail
// 6.3e-5 of the mass): cheaper there, and exact to float rounding.
//
// Accuracy, fast against exact, largest |fast − exact| / exact per pixel (gaussian_blur_test.cpp):
//   smooth positive image (≤ 4:1), σ = 0.25 … 10.7:        ≤ 2.5e-4 (tested 1e-3)
//   1:1000 step edge, FIR σ (< 2):                         ≤ 1.7e-3 (tested 2.5e-3; at σ 1.64,
//        where the ±4σ truncation's tail, 6.3e-5 of the mass, meets the 1000× brighter side;
//        below σ 1.5: 1.4e-5)
//   1:1000 step edge, recursive σ (>= 2):                  ≤ 8.3e-2 (tested 0.1)
// The last is the recursive filter's only weakness: Deriche's fit of exp(−x²/2) is off by up to
// 5.2e-4 of the peak (kDerichePeakError), which is large against the Gaussian's tail 3–6σ from a
// 1000× brighter region, where the exact value is mostly that tail. In the Reinhard operator it
// moves Ld by |ΔV1| / (1 + V1) <= 8.4e-4 there (reinhard_local_test.cpp).
// Cost on 4960 × 3380 (16.8 Mpx; 2 cores, wall, quiet machine): recursive 21 ms at any σ; FIR
// 3.8 ms (σ 0.25), 6.1 ms (σ 0.64), 7.6 ms (σ 1.02), 9.5 ms (σ 1.64), 16 ms (σ 2.62); a
// streaming copy of the image as RGB floats 5–9 ms.
#pragma once

#include <span>
#include <string_view>
#include <vector>

namespace darkroom {

enum class GaussianMethod {
  direct,   // exact reference: direct separable sums to ceil(5σ), double accumulation
  deriche,  // fast: Deriche 1993 4th-order recursive filter (direct FIR below direct_below_sigma)
};

std::string_view to_string(GaussianMethod method);
// "direct" or "deriche"; throws UserError naming `option` otherwise.
GaussianMethod parse_gaussian_method(std::string_view text, std::string_view option);

struct GaussianBlurSettings {
  GaussianMethod method = GaussianMethod::deriche;
  // The fast path uses a direct float FIR (radius ceil(4σ)) below this σ, the recursive filter
  // at and above it. 2 px: measured on 16.8 Mpx (2 cores, wall), the FIR takes 9.5 ms at σ 1.64
  // (radius 7) and 16 ms at σ 2.62 (radius 11), the recursive filter 21 ms at any σ; below 2 the
  // FIR is also the closer one on a 1:1000 edge (1.7e-3 against 8.3e-2, see above). (σ 2.62 by
  // FIR would save 5 ms more, but its edge error there, 5e-3, is past the FIR's tested 2.5e-3.)
  double direct_below_sigma = 2.0;
};

// Deriche's 4th-order fit of exp(−x²/2): largest absolute error over x >= 0, as a fraction of
// the peak (computed from the published constants on a 1e-4 grid).
inline constexpr double kDerichePeakError = 5.2e-4;

// Radius (taps each side) of the direct kernel: ceil(truncation · σ), at least 1.
int gaussian_radius(double sigma, double truncation);

// Blurs `in` (width × height) into `out` (same size; must not alias `in`). σ in pixels; σ <= 0
// copies. Non-finite input is the caller's business (it spreads like any value would).
// `scratch`: empty, or width × height floats the fast path may use as its intermediate plane, so
// that a caller blurring many times allocates (and page-faults) once.
void gaussian_blur(std::span<const float> in, std::span<float> out, int width, int height,
                   double sigma, const GaussianBlurSettings& settings = {},
                   std::span<float> scratch = {});
std::vector<float> gaussian_blur(std::span<const float> in, int width, int height, double sigma,
                                 const GaussianBlurSettings& settings = {});

}  // namespace darkroom
