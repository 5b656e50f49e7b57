// An allocator for the filters' largest scratch buffers (nfor's window
// weights, tens of megabytes at 256^2) that asks the kernel for transparent
// huge pages: where THP is in "madvise" mode (Debian's default), first
// touching such a buffer otherwise costs thousands of page faults, a
// noticeable share of nfor's first pass. Small requests, and kernels without
// THP, get ordinary memory.
//
// Elements are default-initialised: sizing a vector of floats writes
// nothing, so its pages are first touched by the threads that fill it, not
// cleared by one thread up front. Only for buffers whose every element is
// written before it is read.
#pragma once

#include <sys/mman.h>

#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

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
  void construct(U*) noexcept {
    static_assert(std::is_trivially_default_constructible_v<U>);
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {  // C++20 derives !=
    return true;
  }
};

}  // namespace kiln
