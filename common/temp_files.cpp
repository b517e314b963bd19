// Removal of registered temporary files on SIGINT, SIGTERM and SIGHUP. See temp_files.h.
#include "common/temp_files.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <filesystem>
#include <cassert>
#include <cstring>
#include <mutex>

namespace darkroom {

namespace {

// Fixed storage: the handler may only use async-signal-safe calls (unlink, raise), so it reads
// plain buffers whose state is published through lock-free atomics.
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
enum : int { kFree = 0, kWriting = 1, kReady = 2 };
std::atomic<int> slot_state[kSlots];
char slot_path[kSlots][kPathMax];
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void remove_temp_files_and_reraise(int signal_number) {
  remove_temp_files_now();
  ::signal(signal_number, SIG_DFL);
  ::raise(signal_number);
}

void install_handler_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction current {};
      if (::sigaction(signal_number, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) continue;
      struct sigaction action {};
      action.sa_handler = remove_temp_files_and_reraise;
      sigemptyset(&action.sa_mask);
      ::sigaction(signal_number, &action, nullptr);
    }
  });
}

}  // namespace

void remove_temp_files_now() {
  for (int i = 0; i < kSlots; ++i)
    if (slot_state[i].load(std::memory_order_acquire) == kReady) ::unlink(slot_path[i]);
}

void register_temp_file(const std::string& path) {
  if (path.size() >= kPathMax) return;
  install_handler_once();
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (slot_state[i].compare_exchange_strong(expected, kWriting, std::memory_order_acq_rel)) {
      std::memcpy(slot_path[i], path.c_str(), path.size() + 1);
      slot_state[i].store(kReady, std::memory_order_release);
      return;
    }
  }
  assert(!"more than 64 temporary files at once");
}

void unregister_temp_file(const std::string& path) {
  for (int i = 0; i < kSlots; ++i)
    if (slot_state[i].load(std::memory_order_acquire) == kReady && path == slot_path[i]) {
      slot_state[i].store(kFree, std::memory_order_release);
      return;
    }
}

void remove_stale_temp_files(const std::string& folder, const std::string& prefix) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    std::size_t end = prefix.size();
    while (end < name.size() && name[end] >= '0' && name[end] <= '9') ++end;
    if (end == prefix.size() || end - prefix.size() > 9) continue;
    const pid_t pid = pid_t(std::stol(name.substr(prefix.size(), end - prefix.size())));
    if (pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;  // alive, or not ours to judge
    std::filesystem::remove(entry.path(), ec);
  }
}

}  // namespace darkroom
