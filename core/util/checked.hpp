// Sizes computed from counts that a file claims: nothing instead of a value that wrapped around.
// Readers compare such sizes with the bytes they hold as `offset > len || bytes > len - offset`.
#pragma once
#include <cstdint>
#include <optional>

namespace gd {

inline std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

inline std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b) {
  std::uint64_t r;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

// Whether [offset, offset + bytes) lies inside a buffer of len bytes, without forming offset + bytes.
inline bool fits(std::uint64_t offset, std::uint64_t bytes, std::uint64_t len) {
  return offset <= len && bytes <= len - offset;
}

}  // namespace gd
