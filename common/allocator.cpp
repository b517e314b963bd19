#include "common/allocator.h"

#include <malloc.h>

namespace darkroom {

void keep_freed_memory() {
  // 32 MB is glibc's largest mmap threshold (HEAP_MAX_SIZE / 2 on 64-bit); setting either value
  // also turns off glibc's own adjustment of both.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace darkroom
