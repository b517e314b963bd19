// The noise of an image's finest detail, per band of its base layer, and the base level below
// which the signal is at the noise: Durand's noise floor (durand.h).
//
// Per 4×4 block of pixels and per channel R, G, B (a channel <= 0 anywhere in the block leaves
// it out), on log10 of the channel: the diagonal Haar coefficients of the four 2×2 sub-blocks,
// h1 = (v00 − v01 − v10 + v11) / 2, and the same of the sub-blocks' means, h2. Smooth shading,
// gradients and edges along rows or columns cancel in both. White noise of σ per pixel gives
// both a spread of σ and σ/2; texture and edges, whose energy grows with the scale as natural
// images' does, give h2 at least h1's spread. So, with s1, s2 the robust spreads (1.4826 ·
// median |h|) of a band, the noise is taken as n² = 4/3 · (s1² − s2²), clamped at 0: all of s1
// for white noise, none for texture whose h2 spreads as much as its h1 — a lower bound of the
// noise wherever texture spreads at least as much at the coarser scale (foliage, grain,
// lettering), so that texture is not mistaken for noise. In log10 units, n is the relative
// noise over ln 10. A band is half a stop of the base (log10 F; a block's band is its mean
// base), n the largest of its three channels'; histograms of |h| in sixteenth decades (integer
// counts: the same for any thread count).
//
// The floor: scanning the bands with at least kMinBlocks blocks from the darkest up, the run of
// bands whose noise exceeds 1 / (snr · ln 10) — whose signal is below `snr` times its noise —
// ends at the floor: the upper edge of its last band. None (−Inf) when the darkest band is not
// noisy: noise is the dark end's, and a band higher up is not a noise floor. At most the median
// base, so that the upper half of the scene keeps its compression on an image that is noisy
// everywhere (a render at a few samples per pixel).
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <vector>

namespace darkroom {

class DetailNoise {
 public:
  static constexpr double kBandLog10 = 0.15051499783199059;  // half a stop
  static constexpr int kMinBlocks = 64;
  static constexpr int kRows = 4;  // rows per call of add_rows

  // Bands over [log_min, log_max] (log10 I of the present pixels; the base lies within).
  DetailNoise(double log_min, double log_max);
  // Adds the blocks of kRows successive pixel rows (`channels` interleaved samples, R, G, B
  // first) with their base rows (log10 F, −Inf where absent), `width` pixels each. Thread-safe
  // (per-thread counts).
  void add_rows(const float* const* rgb, int channels, const float* const* base, int width);

  struct Band {
    double low = 0;            // log10 F at the band's lower edge
    std::uint64_t blocks = 0;  // 4×4 blocks (the most of any channel)
    double noise = 0;          // n above, the largest channel's (log10 units); 0 when too few
  };
  std::vector<Band> bands() const;
  // The floor in log10 F for a signal-to-noise ratio `snr`, or −Inf (above).
  double floor(double snr) const;

 private:
  static constexpr int kBins = 64;  // |h| from 1e-4 to 1, sixteenth decades
  static constexpr double kBinsPerDecade = 16;
  static constexpr double kLowestLog10 = -4;
  double log_min_;
  int bands_;
  // Per band, channel and scale (h1, h2): a histogram of kBins.
  mutable tbb::enumerable_thread_specific<std::vector<std::uint32_t>> counts_;
};

}  // namespace darkroom
