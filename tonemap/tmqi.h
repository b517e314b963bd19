// The Tone-Mapped image Quality Index (TMQI) of Yeganeh & Wang 2013, "Objective Quality
// Assessment of Tone-Mapped Images", IEEE TIP 22(2), 657-667: how well an 8-bit picture keeps the
// structure of the HDR scene it was made from (S, sect. II-A) and how natural its brightness and
// contrast are (N, sect. II-B), combined as Q = a·S^α + (1−a)·N^β (sect. II-C).
//
// The conventions follow the authors' reference implementation, so that scores agree with it:
//   - luminance Y = 0.2126 R + 0.7152 G + 0.0722 B, for the HDR of its linear values and for the
//     picture of its 8-bit code values 0..255 (no decoding of the display encoding);
//   - the HDR luminance stretched to [0, 2^32 − 1]: (Y − Ymin)·round((2^32 − 1)/(Ymax − Ymin));
//   - local statistics with an 11 × 11 Gaussian window of σ = 1.5 px (weights summing to 1) over
//     whole windows only (no border handling: an image of W × H gives (W−10) × (H−10) values),
//     variances as E[x²] − E[x]², the standard deviations of negative ones taken as 0;
//   - five scales, each the 2 × 2 block means of the previous one (an odd last row or column
//     averaged with itself), at 16, 8, 4, 2, 1 cycles/degree for the CSF thresholds;
//   - naturalness from the mean of the picture's luminance and the mean of the standard deviations
//     (with N − 1) of its 11 × 11 blocks tiled from the top-left corner; a partial block at the
//     right or bottom edge is padded with zeros to 11 × 11 and weighs by the pixels it covers
//     (MATLAB blkproc's zero padding, its output cropped to the image).
// Where the reference's arithmetic has no meaningful answer we choose (and say so):
//   - a window whose HDR luminance is constant has σ = 0 (the reference's E[x²] − E[x]² leaves
//     rounding noise of up to a few 2^-52 of E[x²] there): variances below 64·2^-52·E[x²] count
//     as 0;
//   - a flat HDR (Ymax = Ymin) stretches to all zeros; a range over 2^32 − 1, whose rounded
//     factor would be 0, is stretched with the unrounded factor;
//   - a scale whose mean fidelity is <= 0 (a picture anti-correlated with the scene) makes S = 0,
//     where the reference would raise a negative number to a fractional power.
#pragma once

#include <array>
#include <vector>

#include "common/image.h"

namespace darkroom {

inline constexpr int kTmqiScales = 5;
// The smallest width and height TMQI can score: the fifth scale, ceil(side / 16) pixels, must
// still hold one 11 × 11 window.
inline constexpr int kTmqiMinSide = 161;

struct TmqiScore {
  double q = 0;  // overall quality, sect. II-C
  double s = 0;  // structural fidelity, the weighted geometric mean of `scales`
  double n = 0;  // statistical naturalness
  std::array<double, kTmqiScales> scales{};  // mean local structural fidelity per scale, finest first
  double mean = 0;      // mean luminance of the picture, in codes (naturalness' brightness term)
  double contrast = 0;  // mean 11 × 11 block standard deviation, in codes (its contrast term)
};

// The HDR side, prepared once so that several pictures can be scored against one input: the
// stretched luminance at each of the five scales.
struct TmqiReference {
  int width = 0, height = 0;
  std::array<std::vector<double>, kTmqiScales> levels;
  std::array<int, kTmqiScales> widths{}, heights{};
};

// `hdr`: R, G, B in channels 0..2 (scene-linear, any scale, finite). UserError when it is smaller
// than kTmqiMinSide on either side or holds a non-finite value.
TmqiReference tmqi_reference(const Image& hdr);

// `ldr`: the picture's R, G, B in channels 0..2 as display values in [0, 1] (what tonemap writes,
// or an 8-bit file as read_image returns it); each value is taken as its 8-bit code
// (quantize_8bit). UserError when its size differs from the HDR's.
TmqiScore tmqi(const TmqiReference& hdr, const Image& ldr);
TmqiScore tmqi(const Image& hdr, const Image& ldr);

}  // namespace darkroom
