// A render's exact state on disk. See render_state.h.
#include "renderer/render_state.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/temp_files.h"

namespace darkroom {

namespace {

constexpr const char* kMagic = "darkroom render state 1";

std::string key_line(const RenderStateKey& k, std::int64_t done) {
  return fmt::format("scene {} seed {} offset {} done {} crop {} {} {} {} albedo {} normal {} depth {} sampler {} "
                     "strategy {}",
                     k.scene_hash, k.seed, k.sample_offset, done, k.crop.x, k.crop.y, k.crop.width, k.crop.height,
                     int(k.albedo), int(k.normal), k.max_depth, k.sampler, k.strategy);
}

std::size_t value_count(const RenderStateKey& k) {
  const std::size_t per_plane = std::size_t(k.crop.width) * std::size_t(k.crop.height) * 3;
  return per_plane * (2 + int(k.albedo) + int(k.normal));
}

}  // namespace

void write_render_state(const std::string& path, const RenderStateKey& key, const RenderState& state) {
  const std::filesystem::path target(path);
  remove_stale_temp_files(target.has_parent_path() ? target.parent_path().string() : ".",
                          target.filename().string() + ".tmp-");  // left by a SIGKILL mid-write
  const std::string temp = fmt::format("{}.tmp-{}", path, ::getpid());
  register_temp_file(temp);
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) {
    unregister_temp_file(temp);
    fail("cannot write {}: {}", path, std::strerror(errno));
  }
  const std::string header = std::string(kMagic) + "\n" + key_line(key, state.done) + "\n";
  bool ok = std::fwrite(header.data(), 1, header.size(), file) == header.size();
  for (const std::vector<double>* plane : {&state.sum, &state.sum2, &state.albedo, &state.normal})
    if (!plane->empty())  // an absent AOV's data() may be null, which fwrite must not get
      ok = ok && std::fwrite(plane->data(), sizeof(double), plane->size(), file) == plane->size();
  ok = std::fflush(file) == 0 && ok;
  ok = ::fsync(::fileno(file)) == 0 && ok;  // on disk before the rename makes it the state
  const int saved = errno;
  ok = std::fclose(file) == 0 && ok;
  if (!ok || std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = ok ? errno : saved;
    ::unlink(temp.c_str());
    unregister_temp_file(temp);
    fail("cannot write {}: {}", path, std::strerror(error));
  }
  unregister_temp_file(temp);
}

RenderState read_render_state(const std::string& path, const RenderStateKey& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail("cannot read render state {}: {}", path, std::strerror(errno));
  std::string magic, line;
  std::getline(in, magic);
  std::getline(in, line);
  if (!in || magic != kMagic) fail("{}: not a Darkroom render state", path);
  std::istringstream fields(line);
  std::string word;
  std::int64_t done = -1;
  for (int i = 0; i < 7 && fields >> word; ++i) {
    if (word == "done") fields >> done;
    else fields >> word;  // compared as a whole line below
  }
  if (!(done > 0)) fail("{}: malformed render state (no sample count)", path);
  if (line != key_line(key, done))
    fail("{}: a state of another render (want '{}', found '{}')", path, key_line(key, done), line);
  RenderState state;
  state.done = done;
  const std::size_t per_plane = std::size_t(key.crop.width) * std::size_t(key.crop.height) * 3;
  for (std::vector<double>* plane : {&state.sum, &state.sum2, &state.albedo, &state.normal}) {
    const bool present = plane == &state.sum || plane == &state.sum2 || (plane == &state.albedo && key.albedo) ||
                         (plane == &state.normal && key.normal);
    if (!present) continue;
    plane->resize(per_plane);
    in.read(reinterpret_cast<char*>(plane->data()), std::streamsize(per_plane * sizeof(double)));
  }
  if (!in || in.peek() != std::ifstream::traits_type::eof())
    fail("{}: truncated or overlong render state ({} values expected)", path, value_count(key));
  return state;
}

}  // namespace darkroom
