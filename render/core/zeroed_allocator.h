// An allocator for large arrays whose all-zero bytes are their default value
// (the Film's exact sums): memory comes zeroed from the system (fresh
// anonymous pages, or calloc for small blocks) and value-less construction
// writes nothing. Sizing a vector of 4 million pixels then touches none of its
// pages; each is first touched where it is first written, by the render's
// threads, instead of being cleared by one thread up front.
//
// Only for vectors sized once: growing a vector again within its capacity
// would expose the bytes earlier elements left there.
#pragma once

#include <sys/mman.h>

#include <cstdint>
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
    const size_t bytes = n * sizeof(T);
    if (bytes >= kLarge) {
      // Fresh anonymous pages, aligned to 2 MiB and offered to the kernel as
      // huge pages: a 4 GB film then takes two thousand page faults, not a
      // million (each one costly on a virtual machine).
      const size_t size = roundUp(bytes);
      void* raw =
          mmap(nullptr, size + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (raw == MAP_FAILED) throw std::bad_alloc();
      const uintptr_t start = uintptr_t(raw), aligned = (start + kHuge - 1) & ~(kHuge - 1);
      if (aligned > start) munmap(raw, aligned - start);
      const uintptr_t end = aligned + size, rawEnd = start + size + kHuge;
      if (rawEnd > end) munmap(reinterpret_cast<void*>(end), rawEnd - end);
      madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);
      return reinterpret_cast<T*>(aligned);
    }
    void* p = std::calloc(n, sizeof(T));
    if (!p) throw std::bad_alloc();
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept {
    const size_t bytes = n * sizeof(T);
    if (bytes >= kLarge)
      munmap(p, roundUp(bytes));
    else
      std::free(p);
  }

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

 private:
  static constexpr size_t kHuge = size_t(2) << 20, kLarge = size_t(32) << 20;
  static size_t roundUp(size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }
};

}  // namespace kiln
