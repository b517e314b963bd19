// JPEG output straight through libjpeg-turbo (image_codecs.h says why not through OpenImageIO):
// 8-bit RGB (alpha dropped), the --quality given, libjpeg's defaults otherwise (4:2:0 chroma,
// the accurate integer DCT, standard Huffman tables), as OpenImageIO's writer wrote it before. The
// metadata is what OpenImageIO reads back as ImageDescription: the description and one
// name=value line per attribute (as in TIFF), in a COM marker; OpenImageIO also copied it into
// EXIF and IPTC blocks, which would need an EXIF library for no new information. libjpeg encodes
// on one thread, and that is enough: tonemap -v's write stage at quality 95 takes 0.005, 0.015
// and 0.050 s at 1.1, 4.2 and 16.8 Mpx (2 cores), against 0.37-0.42 s through OpenImageIO, most
// of it loading the library; parallel restart-interval segments would save a few ms of a run.
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <vector>

// clang-format off
#include <jpeglib.h>  // after <cstdio>: it uses FILE and size_t without including them
// clang-format on

#include "common/error.h"
#include "common/image_codecs.h"

namespace darkroom {

namespace {

// libjpeg reports errors by calling error_exit, which must not return: the message is kept and
// control goes back to the setjmp of the step that failed (jpeg_step).
struct JpegError {
  jpeg_error_mgr manager;  // first, so that a j_common_ptr's err is also a JpegError*
  std::jmp_buf jump;
  std::string message;
};

[[noreturn]] void on_jpeg_error(j_common_ptr cinfo) {
  auto* error = reinterpret_cast<JpegError*>(cinfo->err);
  char text[JMSG_LENGTH_MAX];
  (*cinfo->err->format_message)(cinfo, text);
  error->message = text;
  std::longjmp(error->jump, 1);
}

void on_jpeg_message(j_common_ptr) {}  // warnings: libjpeg's own go to stderr

// Owns libjpeg's compressor and the open file; the destructor releases them on every path.
class JpegFile {
 public:
  JpegFile(const std::string& temp, const std::string& path) : path_(path) {
    file_ = std::fopen(temp.c_str(), "wb");
    if (!file_) fail("cannot write {}: {}", path, std::strerror(errno));
    cinfo_.err = jpeg_std_error(&error_.manager);
    error_.manager.error_exit = on_jpeg_error;
    error_.manager.output_message = on_jpeg_message;
    if (!step([&] { jpeg_create_compress(&cinfo_); })) fail_with_error();
    created_ = true;
  }
  ~JpegFile() {
    if (created_) jpeg_destroy_compress(&cinfo_);
    if (file_) std::fclose(file_);
  }
  JpegFile(const JpegFile&) = delete;
  JpegFile& operator=(const JpegFile&) = delete;

  jpeg_compress_struct* cinfo() { return &cinfo_; }
  FILE* file() const { return file_; }
  // Runs `fn` (libjpeg calls only: a longjmp out of it must skip no destructor), false when
  // libjpeg raised an error on the way.
  template <typename Fn>
  bool step(Fn&& fn) {
    if (setjmp(error_.jump)) return false;
    fn();
    return true;
  }
  [[noreturn]] void fail_with_error() const { fail("cannot write {}: {}", path_, error_.message); }
  // Closes the file; UserError when the data did not reach it (a full disk shows up here).
  void close() { close_written_file(file_, path_); }

 private:
  std::string path_;
  JpegError error_{};
  jpeg_compress_struct cinfo_{};
  bool created_ = false;
  FILE* file_ = nullptr;
};

}  // namespace

void write_jpeg(const std::string& temp, const std::string& path, const Image& image,
                const WriteOptions& options) {
  const std::vector<int> channels = channels_to_write(path, image, Format::Jpeg);
  // A marker holds at most 65533 bytes; a longer description is cut there (none of ours is).
  std::string comment = description_with_attributes(image.attributes);
  if (comment.size() > 65533) comment.resize(65533);

  JpegFile out(temp, path);
  jpeg_compress_struct* cinfo = out.cinfo();
  const bool header_ok = out.step([&] {
    jpeg_stdio_dest(cinfo, out.file());
    cinfo->image_width = JDIMENSION(image.width);
    cinfo->image_height = JDIMENSION(image.height);
    cinfo->input_components = 3;
    cinfo->in_color_space = JCS_RGB;
    jpeg_set_defaults(cinfo);
    jpeg_set_quality(cinfo, options.jpeg_quality, TRUE);
    jpeg_start_compress(cinfo, TRUE);
    if (!comment.empty())
      jpeg_write_marker(cinfo, JPEG_COM, reinterpret_cast<const JOCTET*>(comment.data()),
                        unsigned(comment.size()));
  });
  if (!header_ok) out.fail_with_error();

  const std::size_t row_bytes = std::size_t(image.width) * 3;
  std::vector<JSAMPROW> rows;
  bool ok = emit_code_strips(image, channels, 8, [&](int, int count, const void* codes) {
    rows.resize(std::size_t(count));
    auto* bytes = static_cast<JSAMPLE*>(const_cast<void*>(codes));  // libjpeg only reads rows
    for (int r = 0; r < count; ++r) rows[std::size_t(r)] = bytes + std::size_t(r) * row_bytes;
    return out.step([&] { jpeg_write_scanlines(cinfo, rows.data(), JDIMENSION(count)); });
  });
  ok = ok && out.step([&] { jpeg_finish_compress(cinfo); });
  if (!ok) out.fail_with_error();
  out.close();
}

}  // namespace darkroom
