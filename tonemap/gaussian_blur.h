// Gaussian blur of one float plane (width × height, row-major): an exact reference and two fast
// paths.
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
// Both fast paths use a direct float FIR truncated at ceil(4σ) for small σ (tail 6.3e-5 of the
// mass): cheap there, and exact to float rounding. Above it:
// GaussianMethod::decimated (the default), from σ = 2 · min_coarse_sigma = 2.5 px: the plane is
// reduced to 1/F resolution (F = 2, 4 or 8, the largest with σ / F >= 1.25; binomial [1 4 6 4 1]
// / 16 per halving), blurred there by a small FIR, brought back by a quartic B-spline and divided
// by the same chain's response to the image's indicator — the border rule above, with the
// chain's kernel for g. The small FIR's taps give the chain the Gaussian's variance σ² and its
// zero fourth cumulant, at every output phase (gaussian_decimated.cpp). Cost: two full-size
// passes (read for the decimation, write for the upsampling), the rest at 1/4 … 1/64 size.
// GaussianMethod::deriche, from direct_below_sigma: Deriche's 4th-order recursive Gaussian
// (R. Deriche 1993, "Recursively implementing the Gaussian and its derivatives", INRIA RR-1893),
// parallel form (causal + anti-causal, each two 2nd-order sections), O(1) per pixel whatever σ,
// in float. With zero initial state at both ends the parallel form is exactly zero padding;
// dividing by the same filter's response to a row of ones gives the renormalised border above.
//
// Accuracy, fast against exact, largest |fast − exact| / exact per pixel (gaussian_blur_test.cpp):
//   smooth positive image (≤ 4:1), σ = 0.25 … 10.7:   decimated ≤ 2.2e-4, deriche ≤ 2.5e-4
//                                                      (tested 1e-3)
//   smooth, decimated, σ 2.5 … 60, sizes 97 × 60 … 1 × 1, 1 × 70, 70 × 1: ≤ 4.9e-4 (tested 1e-3)
//   1:1000 step edge, FIR σ (< 2):                    ≤ 1.7e-3 (tested 2.5e-3; at σ 1.64,
//        where the ±4σ truncation's tail, 6.3e-5 of the mass, meets the 1000× brighter side;
//        below σ 1.5: 1.4e-5)
//   1:1000 step edge, decimated σ (>= 2.5):           2.2e-2 (σ 2.62), 2.0e-3 (4.19), 3.4e-3
//        (6.71), 1.0e-2 (10.7); ≤ 3.1e-2 over σ 2.5 … 60, the sizes above, both orientations
//        (tested 5e-2). Largest just past each step of F, where σ / F is least (1.25 … 1.35).
//   a spike of 40 on that smooth image, 23 × 17, decimated: ≤ 2.6e-3 (σ 2.62; tested 5e-3)
//   1:1000 step edge, deriche σ (>= 2):               ≤ 8.3e-2 (tested 0.1)
// The edge is the fast paths' weak point: 3–6σ from a 1000× brighter region the exact value is
// mostly the Gaussian's tail, so a kernel error that is small against the peak is large there.
// Deriche's fit of exp(−x²/2) is off by up to 5.2e-4 of the peak (kDerichePeakError); the
// decimated chain's kernel is Gaussian to the fourth cumulant, its sixth and higher cumulants and
// its aliasing shrink as σ / F grows (0.13 on the edge at σ / F = 1, hence min_coarse_sigma
// 1.25). In the Reinhard operator (reinhard_local_test.cpp) the decimated default moves V1 by at
// most 2.8e-4 on the 24-stop ramp and 1.7e-3 on the 1:1000 edge (deriche: 1.25e-3 and 8.1e-2).
// Cost on 4960 × 3380 (16.8 Mpx; 2 cores, wall, min of runs): FIR 3.7 ms (σ 0.25), 4.5 (0.4),
// 5.7 (0.64), 7.5 (1.02), 9.4 (1.64); decimated, each alone, 6.6 ms (σ 2.62, F = 2), 8.1 (4.19,
// F = 2), 5.1 (6.71, F = 4), 4.5 (10.7, F = 8) — 1.2–1.6 ms more each when the plane has left the
// cache —, and 7.1, 5.8, 3.3, 1.9 one after the other through one GaussianBlurSet, which
// decimates the full plane (2.2 ms) once for all four; deriche 18.5–21 ms at any σ; a plane copy
// 1.1 ms. The Reinhard operator's nine blurs: 106 ms with deriche, 62 decimated, 51 in a set.
#pragma once

#include <functional>
#include <span>
#include <string_view>
#include <vector>

#include "common/plane_buffer.h"

namespace darkroom {

enum class GaussianMethod {
  direct,     // exact reference: direct separable sums to ceil(5σ), double accumulation
  deriche,    // Deriche 1993 4th-order recursive filter (direct FIR below direct_below_sigma)
  decimated,  // fast default: blur at 1/2, 1/4 or 1/8 resolution (direct FIR where σ is small)
};

std::string_view to_string(GaussianMethod method);
// "direct", "deriche" or "decimated"; throws UserError naming `option` otherwise.
GaussianMethod parse_gaussian_method(std::string_view text, std::string_view option);

struct GaussianBlurSettings {
  GaussianMethod method = GaussianMethod::decimated;
  // Both fast methods use the direct float FIR (radius ceil(4σ)) below this σ. 2 px, chosen for
  // deriche: measured on 16.8 Mpx (2 cores, wall), the FIR takes 9.5 ms at σ 1.64 (radius 7) and
  // 16 ms at σ 2.62 (radius 11), the recursive filter 21 ms at any σ; below 2 the FIR is also the
  // closer one on a 1:1000 edge (1.7e-3 against 8.3e-2, see above). (σ 2.62 by FIR would save 5
  // ms more, but its edge error there, 5e-3, is past the FIR's tested 2.5e-3.) The decimated
  // method decimates nothing below 2.5 px anyway.
  double direct_below_sigma = 2.0;
  // decimated: σ is blurred at 1/F resolution, F the largest of 2, 4, 8 with σ / F >= this (at
  // least 1); where there is none (σ < 2 · min_coarse_sigma) by the FIR. 1.25: the chain's error
  // grows as σ / F falls; over σ 2.5 … 60 (test above) the smooth error is 4.9e-4 at 1.25, but
  // 1.1e-3 at 1.15 and 2.7e-3 at 1.0, past the tested 1e-3. For the Reinhard σ alone 1.0 would
  // do (only 4.19 moves, to 1/4: smooth 8.7e-4, edge 1.7e-2; the operator 5 ms faster); 2.0 puts
  // 2.62 on the FIR, 6.71 at 1/2, 10.7 at 1/4 (edge <= 5.1e-3, smooth <= 2e-5; operator +23 ms).
  double min_coarse_sigma = 1.25;
};

// Deriche's 4th-order fit of exp(−x²/2): largest absolute error over x >= 0, as a fraction of
// the peak (computed from the published constants on a 1e-4 grid).
inline constexpr double kDerichePeakError = 5.2e-4;

// Radius (taps each side) of the direct kernel: ceil(truncation · σ), at least 1.
int gaussian_radius(double sigma, double truncation);

// Blurs `in` (width × height) into `out` (same size; must not alias `in`). σ in pixels; σ <= 0
// copies. Non-finite input is the caller's business (it spreads like any value would).
// `scratch`: empty, or width × height floats the fast paths may use for their intermediate planes
// (deriche all of it, decimated about 0.58), so that a caller blurring many times allocates (and
// page-faults) once.
void gaussian_blur(std::span<const float> in, std::span<float> out, int width, int height,
                   double sigma, const GaussianBlurSettings& settings = {},
                   std::span<float> scratch = {});
std::vector<float> gaussian_blur(std::span<const float> in, int width, int height, double sigma,
                                 const GaussianBlurSettings& settings = {});

// Several blurs of one plane (the Reinhard operator's nine): blur(σ, out) gives gaussian_blur(in,
// out, width, height, σ, settings, scratch) bit for bit, but the decimated method's reduced planes
// are made on the first σ that needs them and kept for the next, so the full-resolution plane is
// read for decimation once in all. `in` and `scratch` must outlive the set and `in` must not
// change; `scratch` (width × height floats, or empty: then the set allocates about 0.6 of that)
// belongs to the set while it lives.
class GaussianBlurSet {
 public:
  GaussianBlurSet(std::span<const float> in, int width, int height,
                  const GaussianBlurSettings& settings = {}, std::span<float> scratch = {});
  void blur(double sigma, std::span<float> out);
  // Whether blur(σ) is the direct float FIR (the fast methods' small σ).
  bool is_fir(double sigma) const;
  // Several such blurs (each is_fir) in one pass over `in`, row by row, writing no plane:
  // row_fn(y, rows) for every row y, rows[j] being row y of blur(sigmas[j]) bit for bit, valid
  // during the call. Rows of one task come in order; tasks run in parallel, so row_fn may only
  // touch data of its own row. For a caller that consumes the blurs row by row (reinhard-local's
  // scans of its small scales), sparing each blur's plane write and read.
  void fir_rows(std::span<const double> sigmas,
                const std::function<void(int, const float* const*)>& row_fn) const;

 private:
  std::span<const float> in_;
  int width_, height_;
  GaussianBlurSettings settings_;
  std::span<float> scratch_;
  std::span<float> planes_;    // the decimated levels (in scratch_ or own_), once needed
  PlaneVector<float> own_;
  int levels_built_ = 0;
};

}  // namespace darkroom
