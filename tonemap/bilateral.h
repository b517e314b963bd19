// The bilateral filter of Durand & Dorsey 2002 (sect. 3, eq. 2) on one float plane, twice: a
// brute-force reference that is obviously right and slow, and the bilateral grid of Paris &
// Durand 2006 / Chen, Paris & Durand 2007 (splat, blur, slice), which is fast and close to it.
//
//   J(p) = 1/k(p) · Σ_q f(‖p − q‖) · g(|I(p) − I(q)|) · I(q),   k(p) = Σ_q f(‖p − q‖) · g(|I(p) −
//   I(q)|) f, g Gaussians of standard deviation σs (pixels) and σr (value units, e.g. log10
//   luminance).
//
// A plane is width × height floats in row-major order. Non-finite values (Durand uses −Inf for
// black pixels, which have no logarithm) are *absent*: they give no weight to anyone and get
// −Inf back. Borders: only pixels inside the image count (no mirroring, no wrap-around).
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace darkroom {

// Reference: every q with |qx − px|, |qy − py| <= ceil(window_sigmas · σs), weights in float,
// sums in double. O(pixels · (2r+1)²): for tests, --exact and the accuracy chart.
void bilateral_exact(std::span<const float> in, std::span<float> out, int width, int height,
                     double sigma_spatial, double sigma_range, double window_sigmas = 3.0);

// The bilateral grid's sampling. Cells are fractions of σ, the same in x and y (so the filter is
// isotropic on non-square images); finer cells are slower and closer to the reference.
struct BilateralGridSettings {
  // Half a σ per cell by default: Paris & Durand's classical 1σs × 1σr grid gives 40.3 dB (worst
  // crop) of Durand's 8-bit output against the exact path on the shared photographs, half-σ cells
  // 48.1 dB, at the same cost within 3% (splat and slice cost per pixel; the grid stays small).
  double spatial_cell = 0.5;  // grid cell side in units of σs (Paris & Durand 2006's s_s/σs)
  double range_cell = 0.5;    // grid cell depth in units of σr (their s_r/σr)
  // Splatting and slicing are linear interpolations (tents of variance cell²/6 each), which widen
  // the effective Gaussian. true: the grid blur's σ is reduced so that the total variance is σ²
  // (σ_blur² = (σ/cell)² − 1/3 cells², never below (σ/2cell)²). false: σ_blur = σ/cell.
  bool compensate_interpolation = true;
};

// The grid itself, for callers that compute the filter's input row by row on the fly instead of
// holding it in a plane (Durand's fast path: fresh full-size planes cost more to fault in than
// the whole filter). Values must lie in [vmin, vmax]; non-finite values are absent.
class BilateralGrid {
 public:
  // Throws UserError when the grid would be unreasonably large (σs of a pixel or two, or a tiny
  // σr over a huge range) or a parameter is out of range.
  BilateralGrid(int width, int height, double sigma_spatial, double sigma_range, float vmin,
                float vmax, const BilateralGridSettings& settings = {});
  // Splat (value, 1) with trilinear weights. `row_values(y, values)` writes row y's `width`
  // values; it is called once per row, concurrently for different rows.
  void splat(const std::function<void(int y, float* values)>& row_values);
  // The separable 3-D Gaussian, zero outside the grid (nothing wraps around).
  void blur();
  // The filtered values of row y (trilinear slice, then the division); −Inf where absent.
  // Thread-safe after blur().
  void slice_row(int y, const float* values, float* filtered) const;

  int nodes_x() const { return nx_; }
  int nodes_y() const { return ny_; }
  int nodes_z() const { return nz_; }

 private:
  struct Cell {
    int i;    // node below
    float f;  // weight of node i + 1
  };

  int width_, height_, nx_, ny_, nz_;
  float vmin_, inv_cell_r_;
  BilateralGridSettings settings_;
  std::size_t row_floats_;  // one grid row (fixed node y): x, z, (v·w, w)
  // Pixel column x: node below (as a float offset into a grid row) and weight of the next node,
  // in two arrays (not Cells) so the per-pixel loops load them as vectors.
  std::vector<int> column_node_;
  std::vector<float> column_f_;
  std::vector<Cell> row_;
  std::vector<int> band_begin_;  // band j = the pixel rows between node rows j and j + 1
  std::vector<float> grid_;
};

// Fast path on a plane: the grid over [min, max] of the finite values of `in`. `out` may alias
// `in`.
void bilateral_grid(std::span<const float> in, std::span<float> out, int width, int height,
                    double sigma_spatial, double sigma_range,
                    const BilateralGridSettings& settings = {});

}  // namespace darkroom
