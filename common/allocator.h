// The command-line programs' malloc policy.
#pragma once

namespace darkroom {

// Makes glibc's malloc keep the memory it would hand back to the kernel (munmap of blocks under
// 32 MB, madvise trimming of its heaps) for reuse. Why: on our VMs each hand-back costs a TLB
// shootdown across the cores through the hypervisor, and OpenEXR's decoders allocate and free a
// buffer per tile or line block: read_image of a 16.8-Mpx PIZ-tiled EXR took 1.72–1.92 s with
// glibc's defaults and 0.91–1.07 s with this (2 cores). Blocks of 32 MB and more (image planes)
// are still mapped and unmapped as before. Call once, first thing in main.
void keep_freed_memory();

}  // namespace darkroom
