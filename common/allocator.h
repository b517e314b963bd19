// The command-line programs' malloc policy, and the reuse of freed image planes it turns on.
#pragma once

#include <cstddef>

namespace darkroom {

// Makes glibc's malloc keep the memory it would hand back to the kernel (munmap of blocks under
// 32 MB, madvise trimming of its heaps) for reuse. Why: on our VMs each hand-back costs a TLB
// shootdown across the cores through the hypervisor, and OpenEXR's decoders allocate and free a
// buffer per tile or line block: read_image of a 16.8-Mpx PIZ-tiled EXR took 1.72–1.92 s with
// glibc's defaults and 0.91–1.07 s with this (2 cores). Blocks of 32 MB and more, which glibc
// always maps afresh, are image planes: those are kept by PlaneAllocator (reuse_plane below).
// Call once, first thing in main.
void keep_freed_memory();

// Freed image planes (PlaneAllocator's blocks of 2 MiB and more), kept once keep_freed_memory
// has run, up to 1 GiB in all, for the next request of the same rounded size: the next image of
// a batch, or an operator's result in a loop, then faults in no fresh page (a fresh 201 MB plane
// costs 0.3 s of 4 KiB page faults on our VMs, ~20 ms of zeroing with huge pages).
// reuse_plane gives such a block or nullptr; keep_plane takes one back, or returns false when the
// policy is off or the cache full (the caller then frees it).
void* reuse_plane(std::size_t bytes);
bool keep_plane(void* block, std::size_t bytes);

}  // namespace darkroom
