// The programs' memory policy (common/allocator.h): with keep_freed_memory on, a freed image plane
// is handed to the next plane of the same rounded size, and to no other.
#include <gtest/gtest.h>

#include "common/allocator.h"
#include "common/plane_buffer.h"

namespace darkroom {
namespace {

TEST(PlaneReuse, FreedPlaneGoesToTheNextPlaneOfItsSize) {
  keep_freed_memory();  // as every main() does (this process keeps the policy afterwards)
  constexpr std::size_t kFloats = std::size_t(16) << 20;  // 64 MB: above glibc's mmap threshold
  const float* first = nullptr;
  {
    PlaneVector<float> plane(kFloats);
    first = plane.data();
  }
  PlaneVector<float> smaller(kFloats / 2);  // another size: a block of its own
  EXPECT_NE(smaller.data(), first);
  PlaneVector<float> same(kFloats - 100);  // the same 2 MiB-rounded size: the kept block
  EXPECT_EQ(same.data(), first);
  PlaneVector<float> another(kFloats);  // that block is taken now
  EXPECT_NE(another.data(), first);
}

}  // namespace
}  // namespace darkroom
