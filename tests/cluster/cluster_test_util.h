// Helpers for the cluster tests: programs started in the background, files waited for, images
// compared, and a one-node Slurm cluster brought up for one test (tools/slurm_local.sh).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "common/image.h"
#include "tests/support/test_support.h"

namespace darkroom::testing {

inline const std::string kCornellBox = std::string(DARKROOM_SOURCE_DIR) + "/scenes/cornell_box.xml";

// argv started in the background (stdout and stderr to log_file); its pid.
pid_t start_program(const std::vector<std::string>& argv, const std::string& log_file);
// Waits for pid; its exit status, 128 + signal when killed.
int wait_program(pid_t pid);

// Calls `done` every few milliseconds until it returns true or `seconds` have passed.
bool poll_until(double seconds, const std::function<bool()>& done,
                std::chrono::milliseconds interval = std::chrono::milliseconds(20));

// The largest |a - b| / max(|b|, floor) over R, G, B of every pixel; images of other sizes: inf.
double max_relative_rgb_difference(const Image& a, const Image& b, double floor = 1e-6);

std::string read_text(const std::string& path);

// A Slurm controller, node daemon and munged of its own, in a short temporary folder (munge's
// socket path must stay under 108 bytes); SLURM_CONF set for this process and its children.
class LocalSlurm {
 public:
  // Empty when up; else why not (skip_reason set when Slurm is not installed).
  std::string up();
  void down();
  ~LocalSlurm() { down(); }
  bool not_installed() const { return not_installed_; }
  // Waits until squeue lists none of our jobs; false after `seconds`.
  bool wait_idle(double seconds) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  bool running_ = false, not_installed_ = false;
};

}  // namespace darkroom::testing
