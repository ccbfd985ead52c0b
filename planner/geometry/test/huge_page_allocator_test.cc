#include "tendril/geometry/huge_page_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace tendril::planner {
namespace {

// Blocks of 2 MiB or more come 2 MiB aligned (so the kernel can back them
// with huge pages); smaller ones are ordinary; both hold what is stored, and
// growing, copying and freeing work as with std::allocator.
TEST(HugePageAllocatorTest, LargeBlocksAreAlignedAndHoldTheirValues) {
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  std::vector<double, HugePageAllocator<double>> small(1000);
  std::vector<double, HugePageAllocator<double>> large;
  for (int i = 0; i < 700000; ++i) large.push_back(0.5 * i);  // Grows often.
  ASSERT_GE(large.capacity() * sizeof(double), kHugePage);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(large.data()) % kHugePage, 0u);
  for (int i = 0; i < 1000; ++i) small[i] = i;
  const std::vector<double, HugePageAllocator<double>> copy = large;
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(copy.data()) % kHugePage, 0u);
  for (int i = 0; i < 700000; ++i) {
    ASSERT_EQ(copy[i], 0.5 * i) << i;
  }
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(small[i], i);
  large.clear();
  large.shrink_to_fit();
  EXPECT_EQ(large.capacity(), 0u);
}

}  // namespace
}  // namespace tendril::planner
