// Image reading and writing: which codec handles a file (image_codecs.h: OpenEXR for EXR, libpng
// for PNG output, OpenImageIO, loaded on demand, for the rest), and a temporary-file-and-rename
// dance so that no reader ever sees half an image.
#include "common/image_io.h"

#include <ImfVersion.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

#include "common/error.h"
#include "common/exr_parts.h"
#include "common/image_codecs.h"
#include "common/temp_files.h"

namespace darkroom {

namespace {

namespace fs = std::filesystem;

// ---- reading ------------------------------------------------------------------------------

// The cases OIIO reports poorly (or, for a FIFO, would block on) are answered before it runs.
void check_readable(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail("cannot read {}: no such file", path);
  if (fs::is_directory(status)) fail("cannot read {}: is a directory", path);
  if (!fs::is_regular_file(status)) fail("cannot read {}: not a regular file", path);
  if (fs::file_size(path, ec) == 0) fail("cannot read {}: empty file (0 bytes)", path);
  if (::access(path.c_str(), R_OK) != 0) fail("cannot read {}: {}", path, std::strerror(errno));
}

bool has_exr_magic(const std::string& path) {
  std::array<char, 4> magic{};
  FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) return false;
  const bool ok = std::fread(magic.data(), 1, magic.size(), file) == magic.size();
  std::fclose(file);
  return ok && Imf::isImfMagic(magic.data());
}

}  // namespace

Image read_image(const std::string& path, const ReadOptions& options) {
  check_readable(path);
  if (!has_exr_magic(path)) return oiio_codec("read", path).read(path, options);
  // OpenEXR reads the part headers even of files OIIO 2.4 refuses (subsampled chroma).
  const ReadPlan plan = plan_read(path, exr_parts(path), options);
  if (plan.source != ColourSource::ExrRgbaFile) return read_exr_channels(path, plan);
  // RgbaInputFile reads the first part only; this holds for every luminance/chroma file we know
  // of (they predate multipart EXR).
  if (plan.part != 0)
    fail("cannot read {}: luminance/chroma channels are only supported in the first part", path);
  return read_exr_rgba_file(path, plan.layer);
}

// ---- writing ------------------------------------------------------------------------------

namespace {

// OIIO 2.4 reads PFM but cannot write it (its PNM writer has no float mode), and no other Debian
// library does: the format is a three-line header and raw little-endian floats, bottom row first.
void write_pfm(const std::string& temp, const std::string& path, const Image& image) {
  const std::vector<int> channels = channels_to_write(path, image, Format::Pfm);
  static_assert(std::endian::native == std::endian::little, "PFM scale -1 means little-endian");
  FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) fail("cannot write {}: {}", path, std::strerror(errno));
  bool ok = std::fprintf(file, "PF\n%d %d\n-1.0\n", image.width, image.height) > 0;
  std::vector<float> row(std::size_t(image.width) * 3);
  for (int y = image.height - 1; ok && y >= 0; --y) {
    for (int x = 0; x < image.width; ++x)
      for (int i = 0; i < 3; ++i)
        row[std::size_t(x) * 3 + i] = image.at(x, y, channels[std::size_t(i)]);
    ok = std::fwrite(row.data(), sizeof(float), row.size(), file) == row.size();
  }
  const int saved = errno;
  ok = (std::fclose(file) == 0) && ok;
  if (!ok) fail("cannot write {}: {}", path, std::strerror(saved ? saved : errno));
}

// A uniquely named file next to the target, removed again unless it was renamed into place.
class TempFile {
 public:
  TempFile(const std::string& path) {
    const fs::path target(path);
    const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
      fail("cannot write {}: folder {} does not exist", path, folder.string());
    if (fs::is_directory(target, ec)) fail("cannot write {}: is a directory", path);
    // Keep the extension so that OIIO picks the format; cap the name below NAME_MAX.
    const std::string name = target.filename().string().substr(0, 150);
    remove_stale_temp_files(folder.string(), "." + name + ".tmp-");  // left by a SIGKILL
    std::random_device random;
    for (int attempt = 0; attempt < 16; ++attempt) {
      const fs::path candidate = folder / fmt::format(".{}.tmp-{}-{:08x}{}", name, ::getpid(),
                                                      random(), target.extension().string());
      const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd >= 0) {
        ::close(fd);
        path_ = candidate.string();
        register_temp_file(path_);  // removed on SIGINT/SIGTERM too
        return;
      }
      if (errno != EEXIST) fail("cannot write {}: {}", path, std::strerror(errno));
    }
    fail("cannot write {}: cannot create a temporary file in {}", path, folder.string());
  }
  ~TempFile() {
    if (path_.empty()) return;
    ::unlink(path_.c_str());
    unregister_temp_file(path_);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }
  void release() {
    unregister_temp_file(path_);
    path_.clear();
  }

 private:
  std::string path_;
};

}  // namespace

void write_image(const std::string& path, const Image& image, const WriteOptions& options) {
  if (image.empty()) fail("cannot write {}: the image is empty", path);
  assert(image.channels == int(image.channel_names.size()));
  assert(image.pixels.size() == image.pixel_count() * std::size_t(image.channels));
  const Format format = format_of(path);
  check_write_options(path, format, options);
  TempFile temp(path);
  switch (format) {
    case Format::Exr:
      write_exr(temp.path(), path, image, options);
      break;
    case Format::Png:
      write_png(temp.path(), path, image, options);
      break;
    case Format::Pfm:
      write_pfm(temp.path(), path, image);
      break;
    case Format::Jpeg:
      write_jpeg(temp.path(), path, image, options);
      break;
    case Format::Tiff:
    case Format::Hdr:
      oiio_codec("write", path).write(temp.path(), path, image, format, options);
      break;
  }
  if (std::rename(temp.path().c_str(), path.c_str()) != 0)
    fail("cannot write {}: {}", path, std::strerror(errno));
  temp.release();
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {
  }, sb{};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

}  // namespace darkroom
