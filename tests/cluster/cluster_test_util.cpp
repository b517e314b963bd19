#include "tests/cluster/cluster_test_util.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <thread>

extern char** environ;

namespace darkroom::testing {
namespace fs = std::filesystem;

pid_t start_program(const std::vector<std::string>& argv, const std::string& log_file) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_file.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0].c_str(), &actions, nullptr, args.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return pid;
}

int wait_program(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status);
}

bool poll_until(double seconds, const std::function<bool()>& done,
                std::chrono::milliseconds interval) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(interval);
  }
  return true;
}

double max_relative_rgb_difference(const Image& a, const Image& b, double floor) {
  if (a.width != b.width || a.height != b.height) return std::numeric_limits<double>::infinity();
  double worst = 0;
  for (const char* name : {"R", "G", "B"}) {
    const int ca = a.channel_index(name), cb = b.channel_index(name);
    if (ca < 0 || cb < 0) return std::numeric_limits<double>::infinity();
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x) {
        const double va = a.pixel(x, y)[ca], vb = b.pixel(x, y)[cb];
        worst = std::max(worst, std::abs(va - vb) / std::max(std::abs(vb), floor));
      }
  }
  return worst;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string LocalSlurm::up() {
  char pattern[] = "/tmp/drslurm.XXXXXX";
  if (!mkdtemp(pattern)) return "cannot make a temporary folder for Slurm";
  dir_ = pattern;
  std::string output;
  const int status =
      run_command(fmt::format("{}/tools/slurm_local.sh up {}", DARKROOM_SOURCE_DIR, dir_), &output);
  if (status == 77) {
    not_installed_ = true;
    return output;
  }
  running_ = true;  // also on failure: down() stops whatever did start
  if (status != 0) {
    std::string logs;
    run_command(fmt::format("tail -n 5 {}/log/*", dir_), &logs);
    return output + logs;
  }
  setenv("SLURM_CONF", (dir_ + "/slurm.conf").c_str(), 1);
  return {};
}

void LocalSlurm::down() {
  if (running_)
    run_command(fmt::format("{}/tools/slurm_local.sh down {}", DARKROOM_SOURCE_DIR, dir_));
  running_ = false;
  if (!dir_.empty()) {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    dir_.clear();
  }
}

bool LocalSlurm::wait_idle(double seconds) const {
  return poll_until(
      seconds,
      [] {
        std::string out;
        return run_command("squeue --noheader", &out) == 0 && out.empty();
      },
      std::chrono::milliseconds(250));
}

}  // namespace darkroom::testing
