#pragma once
// Build-wide basics: the floating-point type, the version and the assertion macro.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#define RHEODEM_VERSION_MAJOR 0
#define RHEODEM_VERSION_MINOR 1
#define RHEODEM_VERSION_PATCH 0
#define RHEODEM_VERSION_STRING "0.1.0"

namespace rheodem {
using real = double;  // SI units everywhere; double because contact overlaps are ~1e-6 of positions

inline constexpr std::string_view version = RHEODEM_VERSION_STRING;

namespace detail {
// Heap bytes reserved by a set of std::vector-like containers (for memory_bytes() reports).
template <class... V>
std::size_t capacity_bytes(const V&... v) {
  return (std::size_t{0} + ... + (v.capacity() * sizeof(typename V::value_type)));
}
}  // namespace detail
}  // namespace rheodem

// Internal invariant check: always on (cheap, outside inner loops), throws so a caller can report.
#define RHEODEM_ASSERT(cond, msg)                                                              \
  do {                                                                                         \
    if (!(cond)) throw std::logic_error(std::string("rheodem internal error: ") + (msg));     \
  } while (0)
