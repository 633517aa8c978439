// A natural logarithm for positive, normal, finite doubles that the compiler can vectorise (no branch,
// no errno, no special cases), accurate to about 1 ulp: the hot loop of the KL divergence evaluates one
// log per pixel, and glibc's scalar log() was 85% of a frame's gaze statistics.
// Method: x = 2^k * m with m in [sqrt(1/2), sqrt(2)), f = m - 1, s = f / (2 + f), and
// log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)) with the minimax polynomial R of fdlibm's e_log.c
// (Sun Microsystems, freely distributable), and k ln 2 split into a high and a low part.
// The caller guarantees the domain; outside it (0, subnormal, inf, NaN, negative) the result is wrong.
// tests/util/test_fast_log.cpp compares it with std::log.
#pragma once
#include <bit>
#include <cstdint>

namespace gd {

inline double log_positive_normal(double x) {
  constexpr double ln2_hi = 6.93147180369123816490e-01, ln2_lo = 1.90821492927058770002e-10;
  constexpr double lg1 = 6.666666666666735130e-01, lg2 = 3.999999999940941908e-01, lg3 = 2.857142874366239149e-01,
                   lg4 = 2.222219843214978396e-01, lg5 = 1.818357216161805012e-01, lg6 = 1.531383769920937332e-01,
                   lg7 = 1.479819860511658591e-01;
  constexpr std::uint64_t sqrt_half_bits = 0x3fe6a09e667f3bcdULL;  // the bits of sqrt(1/2)
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  // k = the exponent that puts the mantissa in [sqrt(1/2), sqrt(2)); subtracting k from the exponent field.
  const std::int64_t k = static_cast<std::int64_t>(bits - sqrt_half_bits) >> 52;
  const double m = std::bit_cast<double>(bits - (static_cast<std::uint64_t>(k) << 52));
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s, w = z * z;
  const double r = z * (lg1 + w * (lg3 + w * (lg5 + w * lg7))) + w * (lg2 + w * (lg4 + w * lg6));
  const double hfsq = 0.5 * f * f;
  const double dk = static_cast<double>(k);
  return dk * ln2_hi - ((hfsq - (s * (hfsq + r) + dk * ln2_lo)) - f);
}

}  // namespace gd
