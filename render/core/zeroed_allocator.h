// An allocator for large arrays whose all-zero bytes are their default value
// (the Film's exact sums): memory comes zeroed from calloc (fresh pages from
// the system for large blocks, which glibc then does not clear again) and
// value-less construction writes nothing. Sizing a vector of 4 million pixels
// then touches none of its pages; each is first touched where it is first
// written, by the render's threads, instead of being cleared by one thread up
// front. (Large blocks get transparent huge pages from glibc's
// malloc.hugetlb tunable, which kiln sets at start: tools/kiln.cpp.)
//
// Only for vectors sized once: growing a vector again within its capacity
// would expose the bytes earlier elements left there.
#pragma once

#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>

namespace kiln {

template <class T>
struct ZeroedAllocator {
  using value_type = T;
  ZeroedAllocator() = default;
  template <class U>
  ZeroedAllocator(const ZeroedAllocator<U>&) noexcept {}

  T* allocate(size_t n) {
    void* p = std::calloc(n, sizeof(T));
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t) noexcept { std::free(p); }

  // calloc's zeros already are the value (an implicit-lifetime type).
  template <class U>
  void construct(U*) noexcept {
    static_assert(std::is_trivially_copyable_v<U> && std::is_trivially_destructible_v<U>);
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const ZeroedAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace kiln
