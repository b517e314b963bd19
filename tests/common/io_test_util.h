// Helpers of the image I/O tests: the shared data manifest, OpenEXR's own reader as an independent
// reference, small synthetic images, and expectations on UserError messages.
#pragma once

#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/image.h"

namespace darkroom::testing {

struct ManifestEntry {
  std::string file;
  int width = 0, height = 0;
  std::vector<std::string> channels;  // as listed (EXR order: sorted by name)
  std::string notes;
};

inline std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, sep)) items.push_back(item);
  return items;
}

// Rows of MANIFEST.tsv, located by their header names so that a column added later breaks nothing.
inline std::vector<ManifestEntry> read_manifest(const std::filesystem::path& dir) {
  std::ifstream in(dir / "MANIFEST.tsv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = split(line, '\t');
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    ADD_FAILURE() << "MANIFEST.tsv has no column " << name;
    return std::size_t(0);
  };
  const std::size_t file = column("file"), width = column("width"), height = column("height"),
                    channels = column("channels"), notes = column("notes");
  std::vector<ManifestEntry> entries;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line, '\t');
    if (cells.size() < header.size() - 1) {
      ADD_FAILURE() << "short MANIFEST.tsv row: " << line;
      continue;
    }
    ManifestEntry e;
    e.file = cells[file];
    e.width = std::stoi(cells[width]);
    e.height = std::stoi(cells[height]);
    e.channels = split(cells[channels], ',');
    e.notes = notes < cells.size() ? cells[notes] : "";
    entries.push_back(e);
  }
  return entries;
}

// The whole file through Imf::RgbaInputFile, as float RGBA (an independent reference reader).
inline std::vector<float> read_with_rgba_input_file(const std::string& path, int* width = nullptr,
                                                    int* height = nullptr) {
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i dw = file.dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::vector<Imf::Rgba> pixels(std::size_t(w) * h);
  file.setFrameBuffer(pixels.data() - dw.min.x - std::ptrdiff_t(dw.min.y) * w, 1, std::size_t(w));
  file.readPixels(dw.min.y, dw.max.y);
  std::vector<float> out;
  out.reserve(pixels.size() * 4);
  for (const Imf::Rgba& p : pixels)
    out.insert(out.end(), {float(p.r), float(p.g), float(p.b), float(p.a)});
  if (width) *width = w;
  if (height) *height = h;
  return out;
}

// A small image whose every sample differs: v = base + x + 100 y + 0.25 c, scaled.
inline Image ramp_image(int width, int height, std::vector<std::string> names, float scale = 1.0f) {
  Image image(width, height, std::move(names));
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < image.channels; ++c)
        image.at(x, y, c) = scale * (x + 100.0f * y + 0.25f * c);
  return image;
}

// Runs fn and expects a one-line UserError that mentions `file` and, if given, `reason`.
inline void expect_user_error(const std::function<void()>& fn, const std::string& file,
                              const std::string& reason = "") {
  try {
    fn();
    ADD_FAILURE() << "no UserError for " << file;
  } catch (const UserError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(file), std::string::npos)
        << "message does not name the file: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << "message is not one line: " << message;
    if (!reason.empty()) {
      EXPECT_NE(message.find(reason), std::string::npos)
          << "expected '" << reason << "' in: " << message;
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a UserError for " << file << ": " << e.what();
  }
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The filtered rows of a PNG (each a filter type byte and the filtered samples): its IDAT chunks
// joined and inflated by zlib; `size` bytes expected (a test failure otherwise).
inline std::string png_filtered_rows(const std::string& file, std::size_t size) {
  const std::string bytes = read_bytes(file);
  std::string idat;
  for (std::size_t at = 8; at + 12 <= bytes.size();) {  // after the 8-byte signature
    const auto u8 = [&](std::size_t i) { return std::uint32_t(std::uint8_t(bytes[i])); };
    const std::uint32_t length = u8(at) << 24 | u8(at + 1) << 16 | u8(at + 2) << 8 | u8(at + 3);
    if (bytes.compare(at + 4, 4, "IDAT") == 0) idat += bytes.substr(at + 8, length);
    at += 12 + length;
  }
  std::string raw(size + 1, '\0');  // one spare byte: a longer stream shows as a size mismatch
  uLongf raw_size = raw.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_size,
                       reinterpret_cast<const Bytef*>(idat.data()), idat.size()), Z_OK) << file;
  EXPECT_EQ(raw_size, size) << file;
  raw.resize(std::min<std::size_t>(raw_size, size));
  return raw;
}

}  // namespace darkroom::testing
