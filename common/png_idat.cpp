#include "common/png_idat.h"

#include <tbb/task_arena.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <memory>
#include <cassert>
#include <cstdint>
#include <cstdlib>

#include "common/error.h"
#include "common/image_codecs.h"
#include "common/parallel.h"

namespace darkroom {

namespace {

constexpr std::size_t kWindow = 32768;              // deflate's window: the dictionary we prime
constexpr std::size_t kSegmentBytes = 2u << 20;     // filtered bytes per segment by default

enum FilterType : std::uint8_t { kNone = 0, kSub = 1, kUp = 2, kAvg = 3, kPaeth = 4 };
constexpr int kMaskOf[5] = {0x08, 0x10, 0x20, 0x40, 0x80};  // PNG_FILTER_NONE .. PNG_FILTER_PAETH

// PNG spec. sect. 9.4: the Paeth predictor.
inline int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

// PNG spec. sect. 9.2: `row` (n bytes) filtered by `type` against `prior` (the row above, zeros
// for the first row), `bpp` bytes per pixel; out[0] is the type byte.
void filter_row(FilterType type, const std::uint8_t* row, const std::uint8_t* prior, std::size_t n,
                std::size_t bpp, std::uint8_t* out) {
  out[0] = type;
  std::uint8_t* f = out + 1;
  switch (type) {
    case kNone:
      std::copy(row, row + n, f);
      break;
    case kSub:
      for (std::size_t i = 0; i < n; ++i) f[i] = std::uint8_t(row[i] - (i >= bpp ? row[i - bpp] : 0));
      break;
    case kUp:
      for (std::size_t i = 0; i < n; ++i) f[i] = std::uint8_t(row[i] - prior[i]);
      break;
    case kAvg:
      for (std::size_t i = 0; i < n; ++i)
        f[i] = std::uint8_t(row[i] - ((i >= bpp ? row[i - bpp] : 0) + prior[i]) / 2);
      break;
    case kPaeth:
      for (std::size_t i = 0; i < n; ++i)
        f[i] = std::uint8_t(row[i] - (i >= bpp ? paeth(row[i - bpp], prior[i], prior[i - bpp])
                                               : paeth(0, prior[i], 0)));
      break;
  }
}

// libpng's heuristic when several filters are allowed: the one whose residuals, read as signed
// bytes, have the smallest sum of magnitudes (the earliest on ties).
void filter_row_adaptive(int mask, const std::uint8_t* row, const std::uint8_t* prior,
                         std::size_t n, std::size_t bpp, std::uint8_t* out, std::uint8_t* trial) {
  std::uint64_t best = UINT64_MAX;
  for (int t = kNone; t <= kPaeth; ++t) {
    if (!(mask & kMaskOf[t])) continue;
    filter_row(FilterType(t), row, prior, n, bpp, trial);
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i <= n; ++i) sum += trial[i] < 128 ? trial[i] : 256 - trial[i];
    if (sum < best) {
      best = sum;
      std::copy(trial, trial + n + 1, out);
    }
  }
}

// A buffer that only grows and is never zero-filled: segments are encoded in every batch into
// the same ones, so that steady state allocates and page-faults nothing.
struct Bytes {
  std::unique_ptr<unsigned char[]> data;
  std::size_t size = 0, capacity = 0;
  unsigned char* reserve(std::size_t n) {
    if (n > capacity) {
      data = std::make_unique_for_overwrite<unsigned char[]>(n);
      capacity = n;
    }
    return data.get();
  }
};

struct Segment {
  Bytes bytes;             // its part of the zlib stream (room for zlib's header and trailer)
  uLong adler = 1;         // Adler-32 of its filtered rows
  std::size_t length = 0;  // their size in bytes
  bool deflated = false;   // bytes already hold it (its filter was settled by deflating it)
};

constexpr std::size_t kHeaderBytes = 2, kTrailerBytes = 4;  // RFC 1950's frame

// Room for a segment's raw deflate stream: zlib's bound for one call, and a margin for the
// sampled strategy's extra sync flush (an empty stored block and a new block header).
std::size_t deflate_room(std::size_t length) { return compressBound(uLong(length)) + 64; }

// One raw deflate stream (no zlib frame: encode_png_idat writes it), fed in one or two calls.
class Deflater {
 public:
  Deflater(int level, int strategy, const unsigned char* dictionary, std::size_t dictionary_size) {
    if (deflateInit2(&z_, level, Z_DEFLATED, -15, 8, strategy) != Z_OK)
      fail("PNG: zlib could not start (level {})", level);
    if (dictionary_size > 0) deflateSetDictionary(&z_, dictionary, uInt(dictionary_size));
  }
  ~Deflater() { deflateEnd(&z_); }
  Deflater(const Deflater&) = delete;
  Deflater& operator=(const Deflater&) = delete;

  // Deflates n bytes into out (room bytes), ending with `flush` (Z_SYNC_FLUSH: byte-aligned, no
  // final bit; Z_FINISH: the final block); returns the bytes written.
  std::size_t run(const unsigned char* input, std::size_t n, unsigned char* out, std::size_t room, int flush) {
    z_.next_in = const_cast<Bytef*>(input);
    z_.avail_in = uInt(n);
    z_.next_out = out;
    z_.avail_out = uInt(room);
    const int status = deflate(&z_, flush);
    const bool done = flush == Z_FINISH ? status == Z_STREAM_END
                                        : status == Z_OK && z_.avail_in == 0 && z_.avail_out > 0;
    assert(done);  // room holds compressBound's worst case
    (void)done;
    return room - z_.avail_out;
  }

 private:
  z_stream z_{};
};

// What one segment is encoded with: a row filter (kAdaptive: libpng's heuristic per row) and a
// zlib strategy.
constexpr int kAdaptive = -1;
struct SegmentChoice {
  int filter = kAvg;
  int strategy = Z_FILTERED;
};

class IdatEncoder {
 public:
  IdatEncoder(const Image& image, const std::vector<int>& channels, const PngIdatSettings& settings)
      : image_(image), channels_(channels), settings_(settings) {
    bytes_per_sample_ = std::size_t(settings.bits / 8);
    bpp_ = channels.size() * bytes_per_sample_;
    row_bytes_ = std::size_t(image.width) * bpp_;
    segment_rows_ = settings.segment_rows > 0
                        ? settings.segment_rows
                        : int(std::max<std::size_t>(1, kSegmentBytes / (row_bytes_ + 1)));
    const int types = __builtin_popcount(unsigned(settings.filter_mask) & 0xf8u);
    assert(types >= 1);
    int single = kAvg;
    for (int t = kNone; t <= kPaeth; ++t)
      if (settings.filter_mask & kMaskOf[t]) single = t;
    if (settings.sampled_filter)
      filters_ = {kAvg, kPaeth};
    else
      filters_ = {types > 1 ? kAdaptive : single};
  }

  // zlib's strategy: Z_FILTERED as libpng chooses it (the default strategy for unfiltered rows).
  int zlib_strategy(PngStrategy strategy) const {
    if (strategy == PngStrategy::rle) return Z_RLE;
    return settings_.filter_mask == 0x08 && !settings_.sampled_filter ? Z_DEFAULT_STRATEGY : Z_FILTERED;
  }

  int segments() const { return (image_.height + segment_rows_ - 1) / segment_rows_; }

  // Chooses the filter and strategy of segments [first, first + n) into choices (sized for
  // every segment), deflating the ones whose filter only a whole deflate settles into done[0..n).
  // Before any of them is encoded: a segment's dictionary is the filtered rows before it, so it
  // needs the filter of the segment(s) those rows belong to.
  void choose(int first, int n, std::vector<Segment>& done) {
    if (choices_.empty()) choices_.assign(std::size_t(segments()), SegmentChoice{});
    parallel_for_rows(n, [&](int b0, int b1) {
      for (int b = b0; b < b1; ++b) {
        Segment& segment = done[std::size_t(b)];
        segment.deflated = false;
        choices_[std::size_t(first + b)] = choose_segment(first + b, segment);
      }
    }, /*grain=*/1);
  }

  // Segment s: rows [s·segment_rows, ...), deflated with the 32 KiB of filtered rows before it
  // as its dictionary (recomputed here: filtering depends only on a row and the one above).
  void encode(int s, Segment& segment) const {
    if (segment.deflated) return;
    const int r0 = s * segment_rows_, r1 = std::min(image_.height, r0 + segment_rows_);
    const int tail = r0 == 0 ? 0 : std::min<int>(r0, int((kWindow + row_bytes_) / (row_bytes_ + 1)));
    const int t0 = r0 - tail;  // first row filtered
    const std::size_t stride = row_bytes_ + 1;
    thread_local Bytes filtered_buffer;
    std::uint8_t* filtered = filtered_buffer.reserve(std::size_t(r1 - t0) * stride);
    filter_rows(t0, r1, kOwnFilter, filtered);
    const std::uint8_t* input = filtered + std::size_t(tail) * stride;
    const std::size_t have = std::size_t(tail) * stride, dictionary_size = std::min(have, kWindow);
    deflate_segment(s, input, choices_[std::size_t(s)].strategy, filtered + have - dictionary_size,
                    dictionary_size, segment);
  }

  // zlib's two-byte header (RFC 1950): 32 KiB window, and the level class zlib itself records.
  std::array<unsigned char, kHeaderBytes> header() const {
    const int level = settings_.level;
    const unsigned cmf = 0x78, flevel = level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
    unsigned flg = flevel << 6;
    flg += (31 - (cmf * 256 + flg) % 31) % 31;
    return {static_cast<unsigned char>(cmf), static_cast<unsigned char>(flg)};
  }

 private:
  static constexpr int kOwnFilter = -2;

  // Segment s's filtered rows (`input`) deflated with `strategy` into `segment`, its window
  // primed with the dictionary (may be empty). Non-final segments end byte-aligned without the
  // final bit, so that the next one can follow.
  void deflate_segment(int s, const std::uint8_t* input, int strategy, const std::uint8_t* dictionary,
                       std::size_t dictionary_size, Segment& segment) const {
    const int r0 = s * segment_rows_, r1 = std::min(image_.height, r0 + segment_rows_);
    segment.length = std::size_t(r1 - r0) * (row_bytes_ + 1);
    segment.adler = adler32(1, input, uInt(segment.length));
    const int flush = r1 == image_.height ? Z_FINISH : Z_SYNC_FLUSH;
    const std::size_t room = deflate_room(segment.length);
    unsigned char* out = segment.bytes.reserve(kHeaderBytes + room + kTrailerBytes) + kHeaderBytes;
    Deflater deflater(settings_.level, strategy, dictionary, dictionary_size);
    segment.bytes.size = kHeaderBytes + deflater.run(input, segment.length, out, room, flush);
  }

  // Rows [y0, y1) quantised and filtered into `out` (stride row_bytes + 1), with `filter`, or,
  // with kOwnFilter, each with the filter chosen for its segment.
  void filter_rows(int y0, int y1, int filter, std::uint8_t* out) const {
    const int q0 = std::max(0, y0 - 1);  // first row quantised (the prior of row y0)
    const std::size_t stride = row_bytes_ + 1;
    thread_local Bytes raw_buffer, trial_buffer, zero_buffer;
    std::uint8_t* raw = raw_buffer.reserve(std::size_t(y1 - q0) * row_bytes_);
    std::uint8_t* trial = trial_buffer.reserve(stride);
    quantize_rows(image_, channels_, settings_.bits, q0, y1, raw);
    if (bytes_per_sample_ == 2)  // PNG stores 16-bit samples big-endian
      for (std::size_t i = 0; i < std::size_t(y1 - q0) * row_bytes_; i += 2) std::swap(raw[i], raw[i + 1]);
    std::uint8_t* zeros = nullptr;
    if (y0 == 0) {
      zeros = zero_buffer.reserve(row_bytes_);
      std::fill(zeros, zeros + row_bytes_, 0);
    }
    for (int y = y0; y < y1; ++y) {
      const std::uint8_t* row = raw + std::size_t(y - q0) * row_bytes_;
      const std::uint8_t* prior = y == 0 ? zeros : row - row_bytes_;
      std::uint8_t* f = out + std::size_t(y - y0) * stride;
      const int type = filter == kOwnFilter ? choices_[std::size_t(y / segment_rows_)].filter : filter;
      if (type == kAdaptive)
        filter_row_adaptive(settings_.filter_mask, row, prior, row_bytes_, bpp_, f, trial);
      else
        filter_row(FilterType(type), row, prior, row_bytes_, bpp_, f);
    }
  }

  // The sample of segment s (rows r0..r1, `length` filtered bytes) filtered with `filter`: eight
  // slices of `slice` bytes, spread over the segment, one after the other at `out`.
  void sample(int r0, int r1, std::size_t length, std::size_t slice, int filter, std::uint8_t* out) const {
    const std::size_t stride = row_bytes_ + 1;
    thread_local Bytes rows_buffer;
    for (int i = 0; i < 8; ++i) {
      const std::size_t at = slice_start(length, slice, i), take = std::min(slice, length - at);
      const int ra = r0 + int(at / stride), rb = std::min(r1, r0 + int((at + take + stride - 1) / stride));
      std::uint8_t* rows = rows_buffer.reserve(std::size_t(rb - ra) * stride);
      filter_rows(ra, rb, filter, rows);
      std::copy_n(rows + (at - std::size_t(ra - r0) * stride), take, out + std::size_t(i) * slice);
    }
  }
  static std::size_t slice_start(std::size_t length, std::size_t slice, int i) {
    return std::min(length - std::min(length, slice), std::size_t(i) * length / 8);
  }

  // The strategy for segment s's rows filtered with filters_[f], as PngStrategy::sampled takes
  // it: rle and the full search (filtered) each deflate a sample of the segment (eight slices of
  // a 64th, spread over it, at `samples`) as one stream, the output thrown away. First the first
  // half of each slice: when the two differ there by more than kClearMargin, that decides, at
  // half the cost; else the whole slices decide. `ratio`: the sample's deflated size with the
  // strategy taken over its size with rle.
  int sampled_strategy(const std::uint8_t* samples, std::size_t slice, double* ratio) const {
    constexpr double kClearMargin = 0.03;
    const std::size_t half = std::max<std::size_t>(slice / 2, 1);
    const double quick[2] = {double(trial_bytes(samples, slice, half, Z_RLE)),
                             double(trial_bytes(samples, slice, half, filtered_strategy()))};
    *ratio = 1;
    if (quick[1] > quick[0] * (1 + kClearMargin)) return Z_RLE;
    *ratio = quick[1] / quick[0];
    if (quick[0] > quick[1] * (1 + kClearMargin)) return filtered_strategy();
    const double rle = double(trial_bytes(samples, slice, slice, Z_RLE));
    const double full = double(trial_bytes(samples, slice, slice, filtered_strategy()));
    *ratio = rle <= full ? 1 : full / rle;
    return rle <= full ? Z_RLE : filtered_strategy();
  }

  // The segment's filter and strategy. One filter: its sampled strategy (or the fixed one).
  // The sampled filter (avg or paeth) aims at the size the avg filter alone would give (the
  // former default) in the least time: avg's strategy is chosen as above, and paeth with rle
  // (several times faster than the full search) replaces it where that is smaller. Larger on
  // the sample, or smaller by more than kFilterMargin, decides at once. Closer than that the
  // sample cannot tell the filters apart (a 64th has misjudged a 1.5% difference as 3% the other
  // way on a photograph): both filters' rows are deflated whole with rle, avg's full search
  // estimated as that size times the sample's ratio of it to rle, and paeth taken only when its
  // rle deflate is below that by kSafety. The paeth deflate is kept (without a dictionary: the
  // filter of the segments before it is not known yet); avg is deflated again with one (but the
  // first segment, which has none), so that where avg stays the bytes are the former default's.
  SegmentChoice choose_segment(int s, Segment& segment) const {
    const bool sample_strategy = settings_.strategy == PngStrategy::sampled;
    const int fixed = zlib_strategy(settings_.strategy);
    if (!sample_strategy && filters_.size() == 1) return {filters_[0], fixed};
    const int r0 = s * segment_rows_, r1 = std::min(image_.height, r0 + segment_rows_);
    const std::size_t length = std::size_t(r1 - r0) * (row_bytes_ + 1);
    const std::size_t slice = std::max<std::size_t>(length / 64, 1);
    thread_local Bytes sample_buffer;
    std::uint8_t* samples = sample_buffer.reserve(filters_.size() * 8 * slice);
    for (std::size_t f = 0; f < filters_.size(); ++f)
      sample(r0, r1, length, slice, filters_[f], samples + f * 8 * slice);
    double ratio = 1;
    const int avg_strategy = sample_strategy ? sampled_strategy(samples, slice, &ratio) : fixed;
    if (filters_.size() == 1) return {filters_[0], avg_strategy};

    // avg's choice against paeth with rle (or with the fixed strategy) on the sample.
    const std::size_t half = std::max<std::size_t>(slice / 2, 1);
    const int paeth_strategy = sample_strategy ? Z_RLE : fixed;
    const double avg_rle = double(trial_bytes(samples, slice, half, Z_RLE));
    if (!sample_strategy && fixed != Z_RLE) ratio = double(trial_bytes(samples, slice, half, fixed)) / avg_rle;
    const double avg_sample = avg_rle * ratio;
    const double paeth_sample = double(trial_bytes(samples + 8 * slice, slice, half, paeth_strategy)) *
                                (paeth_strategy == Z_RLE ? 1 : ratio);
    constexpr double kFilterMargin = 0.08, kSafety = 0.01;
    if (paeth_sample >= avg_sample) return {kAvg, avg_strategy};
    if (avg_sample > paeth_sample * (1 + kFilterMargin)) return {kPaeth, paeth_strategy};

    // Settled by deflating the segment whole with rle, once per filter.
    thread_local Bytes filtered_buffer;
    thread_local Segment avg_segment;
    std::uint8_t* filtered = filtered_buffer.reserve(length);
    filter_rows(r0, r1, kAvg, filtered);
    deflate_segment(s, filtered, Z_RLE, nullptr, 0, avg_segment);
    filter_rows(r0, r1, kPaeth, filtered);
    deflate_segment(s, filtered, Z_RLE, nullptr, 0, segment);
    const double avg_estimate = double(avg_segment.bytes.size) * ratio;
    const double paeth_estimate = double(segment.bytes.size) * (paeth_strategy == Z_RLE ? 1 : ratio);
    const bool exact = ratio == 1;  // avg's strategy is rle: both sizes are measured, not estimated
    const bool paeth = paeth_estimate < avg_estimate * (exact ? 1 : 1 - kSafety);
    segment.deflated = paeth && paeth_strategy == Z_RLE;
    if (!paeth && s == 0 && avg_strategy == Z_RLE) {  // no dictionary before the first: avg's bytes
      std::swap(segment, avg_segment);
      segment.deflated = true;
    }
    return paeth ? SegmentChoice{kPaeth, paeth_strategy} : SegmentChoice{kAvg, avg_strategy};
  }
  int filtered_strategy() const { return zlib_strategy(PngStrategy::filtered); }

  // The deflated size of the first `n` bytes of each of the eight slices (of `slice` bytes, one
  // after the other at `samples`) as one stream.
  std::size_t trial_bytes(const unsigned char* samples, std::size_t slice, std::size_t n, int strategy) const {
    thread_local Bytes scratch;
    const std::size_t take = std::min(n, slice);
    const std::size_t room = deflate_room(8 * take);
    unsigned char* out = scratch.reserve(room);
    Deflater trial(settings_.level, strategy, nullptr, 0);
    std::size_t written = 0;
    for (int i = 0; i < 8; ++i)
      written += trial.run(samples + std::size_t(i) * slice, take, out + written, room - written,
                           i == 7 ? Z_FINISH : Z_NO_FLUSH);
    return written;
  }

  const Image& image_;
  const std::vector<int>& channels_;
  PngIdatSettings settings_;
  std::size_t bytes_per_sample_ = 1, bpp_ = 3, row_bytes_ = 0;
  int segment_rows_ = 1;
  std::vector<int> filters_;             // the filters a segment may take
  std::vector<SegmentChoice> choices_;   // per segment, from choose
};

}  // namespace

bool encode_png_idat(const Image& image, const std::vector<int>& channels,
                     const PngIdatSettings& settings,
                     const std::function<bool(const unsigned char*, std::size_t)>& write) {
  IdatEncoder encoder(image, channels, settings);
  const int count = encoder.segments();
  // Segments in batches, written in order; a batch bounds the compressed bytes held at once.
  const int batch = 4 * tbb::this_task_arena::max_concurrency();
  std::vector<Segment> done(std::size_t(std::min(batch, count)));
  uLong adler = 1;
  for (int first = 0; first < count; first += batch) {
    const int n = std::min(batch, count - first);
    encoder.choose(first, n, done);
    parallel_for_rows(n, [&](int b0, int b1) {
      for (int b = b0; b < b1; ++b) encoder.encode(first + b, done[std::size_t(b)]);
    }, /*grain=*/1);
    for (int b = 0; b < n; ++b) {
      Segment& segment = done[std::size_t(b)];
      adler = adler32_combine(adler, segment.adler, z_off_t(segment.length));
      unsigned char* begin = segment.bytes.data.get() + kHeaderBytes;
      unsigned char* end = segment.bytes.data.get() + segment.bytes.size;
      if (first + b == 0) {  // the zlib header goes in front of the first segment
        begin -= kHeaderBytes;
        const std::array<unsigned char, kHeaderBytes> header = encoder.header();
        std::copy(header.begin(), header.end(), begin);
      }
      if (first + b == count - 1)  // the stream's Adler-32, big-endian, after the last
        for (int shift = 24; shift >= 0; shift -= 8) *end++ = static_cast<unsigned char>((adler >> shift) & 0xff);
      if (!write(begin, std::size_t(end - begin))) return false;
    }
  }
  return true;
}

}  // namespace darkroom
