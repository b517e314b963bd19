// Shared by the libFuzzer targets: a private temporary folder per process, and writing fuzz
// input into it. Our parsers read files (through OpenEXR, OpenImageIO, pugixml over ifstream),
// so each input is written to a file in that folder and the parser runs on the path, exactly as
// the programs call it. The folder is made in $TMPDIR: tools/fuzz.sh points it to /dev/shm (a
// file per execution on a disk would cost more than the parse) and removes what a crash leaves.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace darkroom::fuzz {

// This process's folder, created on first use, removed at exit. (Never destroyed: the exit
// handler that removes the folder runs after static destructors would have.)
inline const std::string& work_dir() {
  static const std::string& dir = *new std::string([] {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "darkroom-fuzz-XXXXXX").string();
    if (!::mkdtemp(pattern.data())) {
      std::perror("darkroom fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(work_dir(), ignored);
    });
    return pattern;
  }());
  return dir;
}

// Writes bytes to work_dir()/name and returns its path.
inline std::string write_file(const std::string& name, std::string_view bytes) {
  std::string path = work_dir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) {
    std::perror("darkroom fuzz: writing the input");
    std::abort();
  }
  return path;
}

// Empties work_dir() (between executions: a file left by the last input must not be seen).
inline void clear_work_dir() {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(work_dir(), ec))
    std::filesystem::remove_all(entry.path(), ec);
}

// Splits `data` into lines-separated fields ('\n'), for targets that take several strings.
inline std::vector<std::string_view> split_fields(std::string_view data, char separator = '\n') {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    std::size_t end = data.find(separator, start);
    if (end == std::string_view::npos) {
      fields.push_back(data.substr(start));
      return fields;
    }
    fields.push_back(data.substr(start, end - start));
    start = end + 1;
  }
}

}  // namespace darkroom::fuzz
