// The pieces of image_io's implementation that its writers share, and the door to OpenImageIO.
// Internal to common/: nothing here is part of the public I/O interface (image_io.h).
//
// Who handles what. EXR is read and written through OpenEXR (exr_parts.cpp, exr_writer.cpp), PNG
// written through libpng and zlib (png_writer.cpp, png_idat.cpp), JPEG through libjpeg-turbo
// (jpeg_writer.cpp), PFM written by image_io.cpp. Everything else (reading PNG, TIFF, JPEG, .hdr,
// PFM; writing TIFF, .hdr) goes through OpenImageIO, which lives in its own shared library,
// libdarkroom_oiio.so (oiio_codec.cpp), loaded on first use. Why: Debian's
// OpenImageIO pulls 262 libraries into a process (OpenCV, GDAL, OpenVDB, ffmpeg, OpenBLAS with its
// thread pool, ...), and loading them costs 0.36 s of every run on our VMs, more than tone-mapping
// a 16-Mpx image. EXR in; PNG, JPEG or EXR out, which is the pipeline, never pays it.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/image_io.h"
#include "common/png_idat.h"

namespace darkroom {

enum class Format { Exr, Png, Tiff, Jpeg, Hdr, Pfm };

// The format of an output path, from its extension; UserError for an unknown one.
Format format_of(const std::string& path);

// UserError naming `path` for options the format cannot take (bits, levels, filter, compression).
void check_write_options(const std::string& path, Format format, const WriteOptions& options);

// libpng's PNG_FILTER_* mask for a filter name (none, sub, up, avg, paeth, adaptive), or -1.
int png_filter_mask(const std::string& name);

// The PNG deflate strategy of a name (sampled, rle, filtered), or none.
std::optional<PngStrategy> png_strategy(const std::string& name);

// Attributes that describe the encoding rather than the picture (see image_io.h): never written.
bool encoding_attribute(const std::string& name);

// An attribute as text; numbers in the shortest form that reads back to the same value.
std::string attribute_text(const AttributeValue& value);

// What TIFF and JPEG carry as their description: the ImageDescription attribute, then one
// name=value line per other attribute (encoding attributes left out); empty when there is none.
std::string description_with_attributes(const Attributes& attributes);

// The channels a format stores: EXR all of them; the others R, G, B and, where the format holds
// alpha (PNG, TIFF), A. UserError when R, G or B is missing.
std::vector<int> channels_to_write(const std::string& path, const Image& image, Format format);

// The integer codes (8 or 16 `bits`, native byte order) of `channels` of rows [y0, y1), packed
// row after row at `codes`: round(v · max) clamped to [0, max], ties away from zero, NaN to 0
// (OpenImageIO's rule). One thread; vectorised.
void quantize_rows(const Image& image, const std::vector<int>& channels, int bits, int y0, int y1,
                   void* codes);

// The same codes computed in parallel a strip of rows at a time and handed to emit(first row,
// rows, codes) in order; stops early when emit returns false (and then returns false). Strips,
// not the whole image: codes for 16 Mpx would be 48 MB of fresh memory, ~70 ms to fault in on our
// VMs, and the encoder can start early.
using CodeStripSink = std::function<bool(int first_row, int rows, const void* codes)>;
bool emit_code_strips(const Image& image, const std::vector<int>& channels, int bits,
                      const CodeStripSink& emit);

// Whether `name` (without a ":level") is an EXR compression write_exr knows.
bool exr_compression_known(const std::string& name);

// The native writers: write `image` to the temporary file `temp` (renamed into place by the
// caller); UserErrors name `path`.
void write_exr(const std::string& temp, const std::string& path, const Image& image,
               const WriteOptions& options);
// PNG's image data: filtered and deflated on every core (png_idat.h), or by libpng itself on one
// thread, the reference the tests hold the other to. segment_rows: see PngIdatSettings.
enum class PngEncoder { parallel, libpng };
void write_png(const std::string& temp, const std::string& path, const Image& image,
               const WriteOptions& options, PngEncoder encoder = PngEncoder::parallel,
               int segment_rows = 0);

// Closes `file` (and sets it to null) after a writer filled it: a UserError naming `path` when the
// data did not reach the file (a full disk shows up here). For the libpng and libjpeg writers.
void close_written_file(std::FILE*& file, const std::string& path);

// JPEG: 8-bit RGB at options.jpeg_quality, the description in a COM marker (jpeg_writer.cpp).
void write_jpeg(const std::string& temp, const std::string& path, const Image& image,
                const WriteOptions& options);

// What libdarkroom_oiio.so offers: read_image for the formats OpenEXR does not read, and
// writing TIFF and .hdr (to `temp`, errors naming `path`).
struct OiioCodec {
  Image (*read)(const std::string& path, const ReadOptions& options);
  void (*write)(const std::string& temp, const std::string& path, const Image& image,
                Format format, const WriteOptions& options);
};

// The module's entry point (oiio_codec.cpp), looked up by name after dlopen.
extern "C" const OiioCodec* darkroom_oiio_codec();

// The loaded module, loading it on first use: a UserError "cannot <verb> <path>: ..." when it
// cannot be loaded.
const OiioCodec& oiio_codec(const char* verb, const std::string& path);

}  // namespace darkroom
