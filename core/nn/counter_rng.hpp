// Counter-based random numbers (Philox4x32-10, Salmon et al. SC'11, as in Random123, cuRAND and torch):
// a pure function of (counter, key), so a dropout mask or an initial weight is a function of
// (seed, what, where) and repeats bit for bit whatever the thread count or the batch split.
#pragma once
#include <array>
#include <cstdint>

namespace gd::nn {

using PhiloxCounter = std::array<std::uint32_t, 4>;
using PhiloxKey = std::array<std::uint32_t, 2>;

namespace philox_constants {
constexpr std::uint64_t m0 = 0xD2511F53u, m1 = 0xCD9E8D57u;
constexpr std::uint32_t w0 = 0x9E3779B9u, w1 = 0xBB67AE85u;
}  // namespace philox_constants

inline PhiloxCounter philox4x32_10(PhiloxCounter c, PhiloxKey k) {
  using namespace philox_constants;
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

// philox4x32_10 of the 16 counters {c[0] + l, c[1], c[2], c[3]}, l = 0..15, side by side:
// out[j][l] = word j of counter l. The loops over the 16 lanes vectorise (dropout masks draw millions
// of these; one scalar call per 4 pixels was most of a mask's cost).
inline void philox4x32_10_x16(PhiloxCounter c, PhiloxKey k, std::uint32_t (&out)[4][16]) {
  using namespace philox_constants;
  std::uint32_t c0[16], c1[16], c2[16], c3[16];
  for (int l = 0; l < 16; ++l) {
    c0[l] = c[0] + static_cast<std::uint32_t>(l);
    c1[l] = c[1];
    c2[l] = c[2];
    c3[l] = c[3];
  }
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += w0;
      k[1] += w1;
    }
    for (int l = 0; l < 16; ++l) {
      const std::uint64_t p0 = m0 * c0[l], p1 = m1 * c2[l];
      const std::uint32_t n0 = static_cast<std::uint32_t>(p1 >> 32) ^ c1[l] ^ k[0];
      const std::uint32_t n2 = static_cast<std::uint32_t>(p0 >> 32) ^ c3[l] ^ k[1];
      c1[l] = static_cast<std::uint32_t>(p1);
      c3[l] = static_cast<std::uint32_t>(p0);
      c0[l] = n0;
      c2[l] = n2;
    }
  }
  for (int l = 0; l < 16; ++l) {
    out[0][l] = c0[l];
    out[1][l] = c1[l];
    out[2][l] = c2[l];
    out[3][l] = c3[l];
  }
}

inline PhiloxKey philox_key(std::uint64_t seed) {
  return {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
}

// The top 24 bits as a float in [0, 1): every value is exact, and 1 is never returned.
inline float uniform01(std::uint32_t bits) { return static_cast<float>(bits >> 8) * (1.0f / 16777216.0f); }

// Streams keep the users of one seed apart (counter word 3).
enum class RngStream : std::uint32_t { weight_init = 0x1417, dropout_base = 0xD000 };

}  // namespace gd::nn
