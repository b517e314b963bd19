// tonemap's parsers of option values (--lum-weights, --op, --bad-pixels, --encoding,
// --gaussian-style methods) and the partial-render header's darkroom:sampleRanges text. Each
// line of the input is given to every parser. Where a parser has a printer, what it accepted
// must print and parse back to the same value: a check that can fail, not only a crash hunt.
#include <cstdlib>

#include "common/error.h"
#include "common/partial_render.h"
#include "tests/fuzz/fuzz_support.h"
#include "tonemap/bad_pixels.h"
#include "tonemap/display_encoding.h"
#include "tonemap/gaussian_blur.h"
#include "tonemap/luminance.h"
#include "tonemap/tone_operators.h"

namespace {

template <typename F>
void refused_or(F&& parse) {
  try {
    parse();
  } catch (const darkroom::UserError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace darkroom;
  for (std::string_view field : fuzz::split_fields({reinterpret_cast<const char*>(data), size})) {
    refused_or([&] {
      const LuminanceWeights w = parse_luminance_weights(field);
      if (!(parse_luminance_weights(format_luminance_weights(w)) == w)) std::abort();
    });
    refused_or([&] { parse_operators(field); });
    refused_or([&] { parse_bad_pixel_policy(field); });
    refused_or([&] { parse_display_encoding(field); });
    refused_or([&] { parse_gaussian_method(field, "--blur"); });
    refused_or([&] {
      const std::vector<SampleRange> ranges = parse_ranges(std::string(field));
      const std::vector<SampleRange> again = parse_ranges(format_ranges(ranges));
      if (again.size() != ranges.size()) std::abort();
      for (std::size_t i = 0; i < ranges.size(); ++i)
        if (again[i].begin != ranges[i].begin || again[i].end != ranges[i].end) std::abort();
    });
  }
  return 0;
}
