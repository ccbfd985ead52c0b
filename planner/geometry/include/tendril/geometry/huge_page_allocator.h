#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace tendril::planner {

/// A std::allocator for the large arrays of a hierarchy or cutter build
/// (MeshBvh, CrossSectionMesh): a block of
/// 2 MiB or more is aligned to 2 MiB and, on Linux, advised to the kernel as
/// transparent-huge-page memory (madvise(MADV_HUGEPAGE)), so that its first
/// touch takes one page fault per 2 MiB instead of one per 4 KiB (on this
/// project's VMs the faults of a 297k-triangle build's fresh arrays were
/// about a fifth of its time). Smaller blocks, and systems without the
/// advice, get plain operator new memory. Contents and answers do not
/// depend on which.
template <typename T>
class HugePageAllocator {
 public:
  using value_type = T;

  HugePageAllocator() noexcept = default;
  template <typename U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  /// Memory for n objects of T (see the class comment).
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_alloc();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugePage) {
      return static_cast<T*>(::operator new(bytes));
    }
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    // Advice only: if refused, the block is ordinary memory.
    (void)madvise(p, rounded, MADV_HUGEPAGE);
#endif
    return static_cast<T*>(p);
  }

  /// Frees what allocate(n) returned.
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugePage) {
      ::operator delete(p);
    } else {
      std::free(p);
    }
  }

  template <typename U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
  template <typename U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept {
    return false;
  }

 private:
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
};

/// A std::vector whose large blocks are on HugePageAllocator.
template <typename T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace tendril::planner
