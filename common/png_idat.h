// A PNG's image data (the zlib stream of its IDAT chunks) encoded on every core. libpng filters
// and deflates on one thread: 0.36 s of the 4096² sky's 1.3 s EXR -> PNG run, 3.7 s for a 16.8-Mpx
// photograph. Here the rows are cut into segments of about 2 MB, each filtered (PNG spec. sect.
// 9) and deflated by zlib on its own core, the way pigz does: every segment's window is primed
// with the 32 KiB that precede it (the same dictionary a serial deflate would have), non-final
// segments end with a sync flush (byte-aligned, no final bit), the last with the final block, and
// the Adler-32 of the whole stream is combined from the segments'. Any inflater reads the result
// as one stream. The reference is libpng's own serial path (write_png_serial in png_writer.cpp);
// tests hold the two to the same filtered rows.
//
// Why zlib and not libdeflate (measured with a throwaway harness: libdeflate 1.14 per
// 2-MB segment, its final block made non-final afterwards, every stream inflated back). At the
// default level 6 no libdeflate level is both as small as zlib and faster. On the GoldenGate
// photograph at its own 1.1 Mpx (drago, avg filter) libdeflate's files are 4.4% larger at its
// level 6, 3.9% at 7, 3.4% at 9, and as much with the paeth, up or adaptive filter. Upscaled to
// 4.2 Mpx, level 7 is the first below zlib's size for drago (x0.996, 1.55 -> 0.78 s) but not for
// durand (x1.007); level 8 is slower than zlib 6 on drago's. The cold segments (libdeflate
// cannot prime a dictionary) are not the cause: 8-MB segments gain under 0.05%. At levels 1-3
// libdeflate's files are 5-25% smaller than zlib's, in 0.7-1.6x zlib's time.
//
// Internal to common/.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

#include "common/image.h"

namespace darkroom {

// How each segment is deflated (zlib strategies). filtered: zlib's LZ77 search (libpng's choice,
// Z_FILTERED), the smallest on renders and smooth or grey pictures; rle: matches at distance 1
// only (Z_RLE), ~10x faster and on most photographs smaller; sampled: per segment, the one that
// deflates a sample of it (eight slices of a 64th, spread over it) smaller.
enum class PngStrategy { sampled, rle, filtered };

struct PngIdatSettings {
  int bits = 8;           // 8 or 16 bits per sample
  int level = 6;          // zlib level 0..9
  PngStrategy strategy = PngStrategy::sampled;
  int filter_mask = 0x40; // PNG_FILTER_* bits (png_filter_mask): one filter, or several = adaptive
  // Per segment avg, or paeth with Z_RLE where that deflates smaller than avg would (the sample
  // decides, whole rle deflates settle the close cases); filter_mask is then unused.
  bool sampled_filter = false;
  int segment_rows = 0;   // rows per segment; 0 = about 2 MB of filtered rows (tests set small ones)
};

// Calls write(bytes, size) with successive pieces of the zlib stream, in order (each may become
// one IDAT chunk); `channels` as channels_to_write gives them. Returns false as soon as write does.
bool encode_png_idat(const Image& image, const std::vector<int>& channels,
                     const PngIdatSettings& settings,
                     const std::function<bool(const unsigned char*, std::size_t)>& write);

}  // namespace darkroom
