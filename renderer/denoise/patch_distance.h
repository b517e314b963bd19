// The patch distances of nl_means.h for a whole rectangle of centres at one offset: what the
// fast filters share. Each term is computed once per pixel of the rectangle padded by the patch,
// then summed over the patch in x and then in y. The sums are direct (2F + 1 additions each, no
// running sum), so a centre's distance does not depend on the rectangle it was computed in:
// tiles and thread counts change no bit, and no rounding drifts along a row.
#pragma once

#include <vector>

#include "renderer/denoise/buffer.h"

namespace darkroom::denoise {

struct PatchScratch {
  std::vector<float> terms, row_sums;
};

// out[y * tw + x] = the distance between centre (x0 + x, y0 + y) and that centre + (dx, dy): the
// patch mean of the terms of guide channels [c0, c1), averaged over those channels. Centres
// whose neighbour lies outside the image get kDistanceClamp (their weight is never used).
void patch_distances(const Buffer& guide, const Buffer& variance, int c0, int c1, int x0, int y0,
                     int tw, int th, int dx, int dy, int patch_radius, float* out,
                     PatchScratch& scratch);

// The distance of one channel c between centres p and q, straight from the definition, in double.
double exact_patch_distance(const Buffer& guide, const Buffer& variance, int c, int px, int py,
                            int qx, int qy, int patch_radius);

}  // namespace darkroom::denoise
