// Checksums and content hashes: CRC32 (IEEE, as zlib) for file trailers, FNV-1a 64 for cache keys.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace gd {

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

class Fnv64 {
 public:
  Fnv64& add(const void* data, std::size_t size);
  Fnv64& add(std::string_view s) { return add(s.data(), s.size()); }
  template <class T>
  Fnv64& add_value(const T& v) {
    return add(&v, sizeof v);
  }
  std::uint64_t value() const { return h_; }
  std::string hex() const;  // 16 lowercase hex digits

 private:
  std::uint64_t h_ = 14695981039346656037ull;
};

std::string hex64(std::uint64_t v);

// "fnv64hex-size" of a file's whole content: the identity that keys caches of a model's results. (Not
// a CRC32 of the whole file: a file that ends in the CRC32 of its other bytes, as every model file does,
// has the same CRC32 whatever its content: the CRC residue.)
std::string content_identity(std::string_view bytes);

}  // namespace gd
