// Counter-based random numbers (Philox4x32-10, Salmon et al. SC'11, as in Random123, cuRAND and torch):
// a pure function of (counter, key), so a dropout mask or an initial weight is a function of
// (seed, what, where) and repeats bit for bit whatever the thread count or the batch split.
#pragma once
#include <array>
#include <cstdint>

namespace gd::nn {

using PhiloxCounter = std::array<std::uint32_t, 4>;
using PhiloxKey = std::array<std::uint32_t, 2>;

inline PhiloxCounter philox4x32_10(PhiloxCounter c, PhiloxKey k) {
  constexpr std::uint64_t m0 = 0xD2511F53u, m1 = 0xCD9E8D57u;
  constexpr std::uint32_t w0 = 0x9E3779B9u, w1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += w0;
      k[1] += w1;
    }
    std::uint64_t p0 = m0 * c[0], p1 = m1 * c[2];
    c = {static_cast<std::uint32_t>(p1 >> 32) ^ c[1] ^ k[0], static_cast<std::uint32_t>(p1),
         static_cast<std::uint32_t>(p0 >> 32) ^ c[3] ^ k[1], static_cast<std::uint32_t>(p0)};
  }
  return c;
}

inline PhiloxKey philox_key(std::uint64_t seed) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
}

// The top 24 bits as a float in [0, 1): every value is exact, and 1 is never returned.
inline float uniform01(std::uint32_t bits) { return static_cast<float>(bits >> 8) * (1.0f / 16777216.0f); }

// Streams keep the users of one seed apart (counter word 3).
enum class RngStream : std::uint32_t { weight_init = 0x1417, dropout_base = 0xD000 };

}  // namespace gd::nn
