// Storage for whole-image planes: Image::pixels and the local operators' working planes.
//
// Why not a plain std::vector<float>: it zero-fills every new plane (a full write pass nobody
// needs), and a fresh 64 MB plane costs 16 Ki page faults of 4 KiB — in the VMs we run on, those
// faults took longer than the blur that filled the plane. PlaneAllocator leaves values
// uninitialised (vector::resize default-initialises) and puts planes of 2 MiB or more on 2 MiB
// boundaries advised for transparent huge pages (Linux madvise; elsewhere just aligned), which cuts
// the faults 512-fold. In the programs, freed planes are kept for reuse (common/allocator.h).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <utility>
#include <vector>

#include "common/allocator.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace darkroom {

template <typename T>
struct PlaneAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;

  PlaneAllocator() = default;
  template <typename U>
  PlaneAllocator(const PlaneAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    if (void* kept = reuse_plane(rounded)) return static_cast<T*>(kept);  // mapped already
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) {
      ::operator delete(p);
    } else if (!keep_plane(p, (bytes + kHugePage - 1) / kHugePage * kHugePage)) {
      std::free(p);
    }
  }
  // resize(n) default-initialises: floats and bytes stay unwritten until the code writes them.
  template <typename U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
  template <typename U>
  bool operator==(const PlaneAllocator<U>&) const noexcept {
    return true;
  }
};

template <typename T>
using PlaneVector = std::vector<T, PlaneAllocator<T>>;

// Element-wise comparison with a plain vector (tests compare pixels with expected lists).
template <typename T>
bool operator==(const PlaneVector<T>& a, const std::vector<T>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end());
}

}  // namespace darkroom
