#include <gtest/gtest.h>

#include <vector>

#include "core/util/hash.hpp"

using namespace gd;

TEST(Hash, Crc32MatchesZlibCheckValue) {
  // The standard CRC-32 check value of "123456789".
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  // Incremental equals one shot.
  EXPECT_EQ(crc32("6789", 4, crc32("12345", 5)), 0xCBF43926u);
}

// Against the bit-at-a-time definition (reflected polynomial 0xEDB88320), at every alignment and
// for lengths around the 8-byte words the fast path reads.
TEST(Hash, Crc32MatchesTheBitwiseDefinitionAtEveryLengthAndOffset) {
  auto bitwise = [](const unsigned char* p, std::size_t n) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (std::size_t i = 0; i < n; ++i) {
      c ^= p[i];
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
  };
  std::vector<unsigned char> bytes(300);
  std::uint32_t x = 12345;
  for (auto& b : bytes) b = static_cast<unsigned char>((x = x * 1664525u + 1013904223u) >> 24);
  for (std::size_t off = 0; off < 8; ++off)
    for (std::size_t n : {0, 1, 7, 8, 9, 15, 16, 17, 63, 64, 65, 255})
      EXPECT_EQ(crc32(bytes.data() + off, n), bitwise(bytes.data() + off, n)) << off << " " << n;
}

TEST(Hash, Fnv1a64KnownValues) {
  EXPECT_EQ(Fnv64().value(), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv64().add("a").value(), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv64().add("a").hex(), "af63dc4c8601ec8c");
}
