// An allocator for the filters' largest scratch buffers (nfor's window
// weights: 81 floats per pixel in the first pass, 21 MB at 256^2, and 169 in
// the second, 44 MB) that asks the kernel for
// transparent huge pages. Where THP is in "madvise" mode (Debian's default),
// first touching 21 MB otherwise costs some 5000 page faults: on this
// project's 2-core VM nfor's first window-weight pass took 0.09 s against
// 0.035 s for the later ones, which reuse the buffer, and 0.05-0.08 s with
// huge pages. Small requests, and kernels without THP, get ordinary memory.
#pragma once

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace kiln {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr size_t kHugePage = size_t(2) << 20;

  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}

  T* allocate(size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < 2 * kHugePage) {
      if (void* p = std::malloc(bytes)) return static_cast<T*>(p);
      throw std::bad_alloc();
    }
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves small pages
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) { std::free(p); }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {  // C++20 derives !=
    return true;
  }
};

}  // namespace kiln
