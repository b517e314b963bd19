#include "common/allocator.h"

#include <malloc.h>

#include <atomic>
#include <mutex>
#include <utility>
#include <vector>

namespace darkroom {

namespace {

constexpr std::size_t kKeptPlaneBytes = std::size_t(1) << 30;

std::atomic<bool> keeping{false};

struct PlaneCache {
  std::mutex mutex;
  std::vector<std::pair<void*, std::size_t>> blocks;
  std::size_t bytes = 0;
};

// Never destroyed: a plane freed by another static's destructor at exit still finds it, and the
// kept blocks stay reachable (LeakSanitizer reports none).
PlaneCache& cache() {
  static PlaneCache& planes = *new PlaneCache;
  return planes;
}

}  // namespace

void keep_freed_memory() {
  // 32 MB is glibc's largest mmap threshold (HEAP_MAX_SIZE / 2 on 64-bit); setting either value
  // also turns off glibc's own adjustment of both.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  keeping = true;
}

void* reuse_plane(std::size_t bytes) {
  if (!keeping) return nullptr;
  PlaneCache& planes = cache();
  const std::lock_guard<std::mutex> lock(planes.mutex);
  for (auto it = planes.blocks.begin(); it != planes.blocks.end(); ++it) {
    if (it->second != bytes) continue;
    void* block = it->first;
    planes.bytes -= bytes;
    planes.blocks.erase(it);
    return block;
  }
  return nullptr;
}

bool keep_plane(void* block, std::size_t bytes) {
  if (!keeping) return false;
  PlaneCache& planes = cache();
  const std::lock_guard<std::mutex> lock(planes.mutex);
  if (planes.bytes + bytes > kKeptPlaneBytes) return false;
  planes.blocks.emplace_back(block, bytes);
  planes.bytes += bytes;
  return true;
}

}  // namespace darkroom
