// The contact sheet of `tonemap --sheet`: every operator's picture side by side at one readable
// size, each labelled with its name, TMQI and time, and a panel with the input's luminance
// histogram and dynamic range, so that operators can be compared by looking.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "tonemap/tmqi.h"

namespace darkroom {

struct SheetPanel {
  std::string name;                // the operator
  Image picture;                   // display-encoded R, G, B (alpha ignored), values in [0, 1]
  std::optional<TmqiScore> score;  // absent when the input is too small for TMQI
  double seconds = 0;              // the operator's time
};

struct SheetLayout {
  int tile_width = 480;  // every picture resampled to this width (area average), aspect kept
  int columns = 4;
  int margin = 16;
  int font_pixels = 16;
};

// The input's side of the sheet: its name and the luminance (Rec.709 weights) histogram.
struct SheetInput {
  std::string name;
  int width = 0, height = 0;
  std::vector<std::size_t> histogram;  // counts per bin of log2 luminance, bins of `bin_stops`
  double first_stop = 0, bin_stops = 0;
  double min_positive = 0, max = 0;    // of the luminance
  double robust_low = 0, robust_high = 0;  // its 0.1st and 99.9th percentiles (> 0 pixels)
  std::size_t black = 0;               // pixels of luminance <= 0
  double dynamic_range_stops() const;  // log2(max / min_positive), 0 when undefined
};
SheetInput describe_input(const Image& hdr, std::string name, int bins = 96);

// The sheet as a display-encoded RGB image. UserError when no font can be found.
Image contact_sheet(const SheetInput& input, const std::vector<SheetPanel>& panels, const SheetLayout& layout = {});

// `image` resampled to width × height by area averaging (each output pixel the mean of the input
// area it covers; R, G, B only). For the sheet's tiles.
Image resample_area(const Image& image, int width, int height);

}  // namespace darkroom
