#pragma once
// Keeping threads off each other's cache lines. Data that one thread writes inside a parallel
// region must not share a cache line with data another thread reads or writes there: each such
// write makes the other core fetch the line again ("false sharing"): per-thread scratch in
// adjacent objects slows every thread's pass over it. The span is two lines because cores
// prefetch lines in pairs.
#include <cstddef>
#include <cstdint>
#include <new>

namespace rheodem::threads {

inline constexpr std::size_t kFalseSharingSpan = 128;  // bytes

// std::allocator replacement for buffers a thread writes in a parallel region: the block starts
// on a span boundary and is rounded up to whole spans, so no other allocation of the heap shares
// its first or last line.
template <class T>
struct LineAllocator {
  using value_type = T;
  LineAllocator() = default;
  template <class U>
  LineAllocator(const LineAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > (SIZE_MAX - kFalseSharingSpan) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = (n * sizeof(T) + kFalseSharingSpan - 1) / kFalseSharingSpan * kFalseSharingSpan;
    return static_cast<T*>(::operator new(bytes, std::align_val_t{kFalseSharingSpan}));
  }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, std::align_val_t{kFalseSharingSpan}); }
  template <class U>
  bool operator==(const LineAllocator<U>&) const noexcept {
    return true;
  }
};

}  // namespace rheodem::threads
