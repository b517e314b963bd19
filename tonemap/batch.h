// `tonemap`'s work, apart from its option parsing: read each input, fix bad pixels, run each
// operator, encode for the display, write atomically; one failing input never stops the others.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/image_io.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/display_encoding.h"
#include "tonemap/tone_operators.h"

namespace darkroom {

struct BatchOptions {
  std::vector<std::string> inputs;
  std::string output;          // -o: one input; with several operators, <stem>.<op><ext>
  std::string outdir;          // --outdir: <outdir>/<input stem>.<op>.<format>
  std::string format = "png";  // --format, for --outdir
  std::vector<ToneOperator> operators = {ToneOperator::reinhard};
  OperatorSettings settings;
  BadPixelPolicy bad_pixels = BadPixelPolicy::clamp;
  // Unset: sRGB for integer outputs (PNG, TIFF, JPEG), linear for float ones (EXR, HDR, PFM).
  std::optional<DisplayEncodingParams> encoding;
  ReadOptions read;
  WriteOptions write;
  bool verbose = false;   // -v: statistics and stage times per input
  bool tmqi = false;      // --tmqi: score each output against its input (tmqi.h)
  // --tmqi-of: score these existing 8-bit pictures against the one input; nothing is written.
  std::vector<std::string> tmqi_of;
  // --sheet: one labelled image of every operator's picture (contact_sheet.h); -o and --outdir
  // become optional.
  std::string sheet;
  bool progress = false;  // a progress line on stderr (the CLI sets it on a terminal)
};

// Throws UserError when the options cannot work whatever the inputs (no output named, -o with
// several inputs, an unknown output format, --tmqi with outputs that are not 8-bit PNG or TIFF,
// --tmqi-of with an output or several inputs, --sheet with several inputs or a float format).
void validate_batch(const BatchOptions& options);

struct PlannedOutput {
  ToneOperator op;
  std::string path;
};
// Where each operator's result for `input` goes; an empty path when nothing is written (--sheet
// alone).
std::vector<PlannedOutput> plan_outputs(const BatchOptions& options, const std::string& input);

// Seconds spent in each stage of one input (operator and encode summed over its operators).
struct StageTimes {
  double read = 0, tonemap = 0, encode = 0, write = 0;
};

// The in-memory pipeline for one image and operator: fix_bad_pixels must have run; un-premultiplies
// RGBA, runs the operator, applies `encoding`, re-premultiplies when `associated_output` (EXR), and
// sets the output metadata (operator, every parameter used, encoding, Darkroom version).
// `image` is taken by value so the last operator of a batch can run in the input's own buffer.
Image tonemap_image(Image image, ToneOperator op, const OperatorSettings& settings,
                    const DisplayEncodingParams& encoding, bool associated_output,
                    StageTimes* times = nullptr);

// What tonemap_image hands an operator, as a plain RGB image, for tools and tests that call the
// operators themselves: bad pixels fixed (clamp), colour un-premultiplied as tonemap_image does,
// alpha dropped.
Image operator_input_rgb(Image raw);

// Processes every input; messages go to `log` (warnings, errors, -v statistics, progress), scores
// (--tmqi, --tmqi-of) to `results`, one line per picture: "<picture>: TMQI Q=<q> S=<s> N=<n>".
// Returns the number of inputs (with --tmqi-of: pictures) that failed (0 = success).
int run_batch(const BatchOptions& options, std::FILE* log, std::FILE* results = stdout);

}  // namespace darkroom
