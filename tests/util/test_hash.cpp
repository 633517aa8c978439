#include <gtest/gtest.h>

#include "core/util/hash.hpp"

using namespace gd;

TEST(Hash, Crc32MatchesZlibCheckValue) {
  // The standard CRC-32 check value of "123456789".
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  // Incremental equals one shot.
  EXPECT_EQ(crc32("6789", 4, crc32("12345", 5)), 0xCBF43926u);
}

TEST(Hash, Fnv1a64KnownValues) {
  EXPECT_EQ(Fnv64().value(), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv64().add("a").value(), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv64().add("a").hex(), "af63dc4c8601ec8c");
}
