#include "core/util/hash.hpp"

#include <array>
#include <bit>
#include <cstring>

namespace gd {

static_assert(std::endian::native == std::endian::little, "crc32 reads little-endian words");

// Slicing-by-8 (Intel's; as in zlib and the Linux kernel): table k maps a byte that has k more bytes
// after it in an 8-byte word, so 8 bytes take 8 lookups and no dependent shifts between them. The
// byte-at-a-time loop ran at about 1.5 GB/s, a noticeable part of writing and reading a drive's gaze
// cache (hundreds of MB); this one is several times faster. Little-endian words.
static std::array<std::array<std::uint32_t, 256>, 8> make_crc_tables() {
  std::array<std::array<std::uint32_t, 256>, 8> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i)
    for (std::size_t k = 1; k < 8; ++k) t[k][i] = (t[k - 1][i] >> 8) ^ t[0][t[k - 1][i] & 0xFF];
  return t;
}

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  static const auto t = make_crc_tables();
  const auto* p = static_cast<const unsigned char*>(data);
  crc = ~crc;
  for (; size >= 8; size -= 8, p += 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;
    crc = t[7][lo & 0xFF] ^ t[6][(lo >> 8) & 0xFF] ^ t[5][(lo >> 16) & 0xFF] ^ t[4][lo >> 24] ^ t[3][hi & 0xFF] ^
          t[2][(hi >> 8) & 0xFF] ^ t[1][(hi >> 16) & 0xFF] ^ t[0][hi >> 24];
  }
  for (; size > 0; --size, ++p) crc = t[0][(crc ^ *p) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

Fnv64& Fnv64::add(const void* data, std::size_t size) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h_ ^= p[i];
    h_ *= 1099511628211ull;
  }
  return *this;
}

std::string hex64(std::uint64_t v) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[static_cast<std::size_t>(i)] = digits[v & 0xF];
  return s;
}

std::string Fnv64::hex() const { return hex64(h_); }

std::string content_identity(std::string_view bytes) {
  return Fnv64().add(bytes).hex() + "-" + std::to_string(bytes.size());
}

}  // namespace gd
