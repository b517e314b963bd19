// Reading and writing images: EXR through OpenEXR, PNG output through libpng, every other format
// through OpenImageIO, loaded only when a file needs it (image_codecs.h says who does what, and
// why). Every failure is a UserError naming the file and the reason, on one line.
//
// Alpha convention: an Image holds colour associated (premultiplied) with A, as EXR does.
//   - read_image returns associated colour for every format: EXR as stored; PNG/TIFF files with
//     unassociated alpha are premultiplied by OpenImageIO on reading (its default).
//   - write_image stores float formats (EXR; .hdr/.pfm carry no alpha) as given, i.e. associated.
//     Integer formats (PNG, TIFF; JPEG has no alpha) take *straight* (unassociated) colour: the
//     caller un-premultiplies before display encoding; PNG stores it as given, and for TIFF we
//     tell OpenImageIO ("oiio:UnassociatedAlpha" = 1) not to divide by alpha a second time.
//
// Metadata (Image::attributes): reading keeps scalar int, float, double and string header
// attributes (8/16-bit and unsigned ints become int, half becomes float, unsigned ints above
// INT_MAX become double). Everything else is skipped rather than turned into a string, because
// writing a vector or matrix back as a string would change its EXR type: vectors, matrices,
// arrays, timecodes, rationals, box/chromaticities. Also skipped are attributes that describe the
// encoding rather than the picture (they would fight WriteOptions on writing): names starting
// with oiio:, openexr:, tiff:, png:, jpeg:, pnm:, hdr:, and compression, planarconfig, name,
// view, chunkCount, tiles, lineOrder. Names are OpenImageIO's (e.g. EXR "owner" reads as
// "Copyright"): EXRs, read through OpenEXR, get the same renaming for the common standard
// attributes (owner, comments, capDate, expTime, aperture, pixelAspectRatio, xDensity).
// Writing: EXR gets every attribute with its type (int, float, double, string; EXR's standard
// attributes under their own names and types). PNG gets every attribute as a text chunk (numbers
// printed in shortest round-trip form; iTXt for non-ASCII text; keywords PNG cannot hold, over
// 79 characters or not printable ASCII, are left out). TIFF and JPEG have no
// free-form fields, so OIIO writes the ones it knows (Software, Artist, Exif:...) and every
// attribute is also listed as "name=value" lines in ImageDescription (after any description the
// image already had). Radiance .hdr and .pfm hold no metadata.
#pragma once

#include <string>

#include "common/image.h"

namespace darkroom {

struct ReadOptions {
  // EXR multipart: a part name or a decimal index; empty = the first part holding R, G and B
  // (or Y, or a lone R, G or B channel) in the chosen view.
  std::string part;
  // EXR multiview: the view to read. Single-part multiview files: a name from the multiView
  // attribute (empty = the default view, whose channels are unprefixed). Multipart files: without
  // `part`, the first colour part whose "view" attribute matches. Empty = the file's default view.
  std::string view;
  // false: the image comes back as RGB or RGBA (Y-only files are expanded to grey RGB, Y/RY/BY
  // files converted to RGB, G-only files likewise grey). true: every channel of the part, with the
  // file's names (what exrmerge needs), colour first: per layer (unprefixed first, then by name)
  // R, G, B, Y, A, then the rest by name (EXR headers themselves store channels sorted by name).
  // Parts with subsampled channels cannot be read this way (UserError).
  bool all_channels = false;
};

// Reads the top mip level of the chosen part. Attributes carry the file's header metadata.
// Integer formats (PNG, JPEG, 8/16-bit TIFF) come back scaled to [0, 1], not linearised; for
// them two encoding attributes (never written back) say how to decode: kBitsPerSampleAttribute
// (int, 8 or 16) and, where the file or OpenImageIO names one, kColourSpaceAttribute
// (OpenImageIO's name, e.g. "sRGB" or "Linear").
Image read_image(const std::string& path, const ReadOptions& options = {});
inline constexpr const char* kBitsPerSampleAttribute = "oiio:BitsPerSample";
inline constexpr const char* kColourSpaceAttribute = "oiio:ColorSpace";

enum class ExrPixelType { Half, Float };

struct WriteOptions {
  // Half overflows to +-Inf above 65504; Float keeps values exactly.
  ExrPixelType exr_pixel_type = ExrPixelType::Float;
  // none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa, dwab; zip/zips/dwaa/dwab take an optional
  // level ("dwaa:45").
  std::string exr_compression = "zip";
  int bits = 8;           // PNG and TIFF: 8 or 16 bits per channel
  int jpeg_quality = 95;  // 1..100
  // PNG: zlib level 0 (stored, fastest) .. 9 (smallest); 6 is libpng's own default.
  int png_level = 6;
  // PNG row filter: sampled (per 2-MB segment avg, or paeth with zlib's rle where that deflates
  // smaller than avg would: png_idat.h), none, sub, up, avg, paeth (every row), or adaptive
  // (libpng's heuristic: all five tried on each row, the smallest sum of |residuals| kept).
  // sampled by default: files no larger than avg's (the default before it), and on the
  // upscaled 16.8-Mpx photograph 4% smaller and written 3-5x faster (docs/performance.md).
  std::string png_filter = "sampled";
  // PNG deflate strategy (png_idat.h): sampled (per 2-MB segment, whichever of rle and filtered
  // deflates a sample of it smaller), rle (zlib's Z_RLE) or filtered (zlib's LZ77 search,
  // libpng's choice).
  std::string png_strategy = "sampled";
  // Tags the display encoding the caller applied (OpenImageIO colour-space names): "sRGB" (PNG
  // sRGB chunk), "linear" or "GammaCorrected<g>", e.g. "GammaCorrected2.2" (PNG gAMA chunk).
  // Empty: no tag. The pixels are never converted here.
  std::string colour_space;
};

// Writes the image; the format comes from the extension (.exr, .png, .tif/.tiff, .jpg/.jpeg,
// .hdr, .pfm). EXR writes every channel and the data and display windows; the other formats take
// R, G, B (and A for PNG and TIFF) by name and only the data window's pixels. Integer formats take
// values in [0, 1] (clamped, rounded); they get the pixels as given: display encoding is the
// caller's job. Attributes: see the top of this file. The file is written to a temporary name in
// the target folder (".<name>.tmp-<pid>-<random>.<ext>") and renamed into place, so an
// interrupted run never leaves a partial image and a failed write leaves an existing file alone.
void write_image(const std::string& path, const Image& image, const WriteOptions& options = {});

// True when the two paths name the same existing file (same device and inode).
bool same_file(const std::string& a, const std::string& b);

}  // namespace darkroom
