// Which part of a file a read takes, and which of its channels (for every format: the plan), and
// EXR reading, all of it through OpenEXR: luminance/chroma files (OpenImageIO 2.4 cannot open
// those), colour and every-channel reads (faster than through OpenImageIO, and OpenImageIO is not
// loaded for EXR at all: image_codecs.h).
// Internal to common/; nothing here is part of the public I/O interface.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/image.h"
#include "common/image_io.h"

namespace darkroom {

// What part selection needs to know about one EXR part (or one OIIO subimage of another format).
struct PartInfo {
  std::string name;                   // EXR part name; empty when the file has none
  std::string view;                   // multipart files: the part's "view" attribute
  std::vector<std::string> views;     // single-part multiview: the multiView list, default first
  std::vector<std::string> channels;  // channel names
  bool subsampled = false;            // some channel has x or y sampling != 1
  bool deep = false;                  // deep data (not supported)
};

// Reads every part header of an EXR file through OpenEXR (no pixels). UserError when unreadable.
std::vector<PartInfo> exr_parts(const std::string& path);

enum class ColourSource {
  Rgb,         // R, G, B (and A) read as they are
  Grey,        // one channel (Y, or a lone R, G or B) copied to R, G and B (and A)
  ExrRgbaFile  // luminance/chroma or subsampled channels: converted by Imf::RgbaInputFile
};

struct ChannelChoice {
  ColourSource source = ColourSource::Rgb;
  std::vector<std::string> channels;  // Rgb: R,G,B[,A]; Grey: the grey channel[,A]; file names
  std::string layer;                  // the view's channel prefix without the dot ("" = none)
};

// The colour channels of `part` in `view` (empty = default), or nullopt when it has none there.
std::optional<ChannelChoice> choose_colour_channels(const PartInfo& part, const std::string& view);

// Index of the part that `part` (name, decimal index, or empty) and `view` ask for. Without a
// part, the first part with colour channels in the view; when `require_colour` is false and none
// has, part 0. UserError naming `path` for unknown parts or views, or no colour channels.
int select_part(const std::string& path, const std::vector<PartInfo>& parts,
                const std::string& part, const std::string& view, bool require_colour);

// What one read_image takes from a file, decided from its parts alone (both readers use it).
struct ReadPlan {
  int part = 0;
  ColourSource source = ColourSource::Rgb;
  std::vector<std::string> file_channels;   // read these...
  std::vector<std::string> image_channels;  // ...into these (Grey: R,G,B[,A] from Y[,A])
  std::string layer;                        // ExrRgbaFile: the view's channel prefix
};
// The plan for `options`: the part (select_part), and either its colour channels or, with
// all_channels, every channel under its own name, colour first: per layer (the unprefixed one
// first, then by name), R, G, B, Y, A, then the others by name (as OpenImageIO orders the
// usual layouts).
ReadPlan plan_read(const std::string& path, const std::vector<PartInfo>& parts,
                   const ReadOptions& options);

// EXR's standard attributes that OpenImageIO reads under names of its own (owner -> Copyright,
// ...): both our reader and our writer use these names, so a file's metadata looks alike
// whichever reader took it, and goes back under EXR's names and types (string or float).
struct StandardExrAttribute {
  const char* exr;
  const char* ours;
  bool is_float;
};
const std::vector<StandardExrAttribute>& standard_exr_attributes();

// Header attributes that describe the file's structure (channels, windows, tiles, ...): never
// read into Image::attributes, never written from them.
bool structural_exr_attribute(const std::string& name);

// Reads the first part's `layer` through Imf::RgbaInputFile, which converts luminance/chroma
// (subsampled or not) and luminance-only data to RGB: an RGB or RGBA image (if the file has A),
// with the file's windows and its scalar header attributes under their EXR names.
Image read_exr_rgba_file(const std::string& path, const std::string& layer);

// Throws a UserError naming `path` when width × height pixels of `bytes_per_pixel` need more
// memory than this machine has (Linux would let the allocation pass, then kill the process).
void check_pixel_budget(const std::string& path, int width, int height, double bytes_per_pixel);

// Shared by both readers. An uninitialised image for the pixels of `path`; a UserError naming
// it, not a bad_alloc, when its header claims more pixels than memory holds.
Image unfilled_image(const std::string& path, int width, int height,
                     const std::vector<std::string>& channels);

// Reads the plan's channels (Rgb, Grey, or all of them) of its part straight through OpenEXR,
// which converts half and uint to float: an image with the part's windows and scalar attributes.
// Tiled and mipmapped parts give their full-resolution level. Faster than OpenImageIO for EXR
// colour: measured on a 4096² float ZIP file (2 cores), 0.67–0.73 s against 1.06–1.14 s through
// OpenImageIO 2.4's read_image into the same memory; in tonemap on a 16.8-Mpx PIZ-tiled file
// (with keep_freed_memory, common/allocator.h) 0.91–0.96 s against 1.12–1.38 s.
Image read_exr_channels(const std::string& path, const ReadPlan& plan);

}  // namespace darkroom

