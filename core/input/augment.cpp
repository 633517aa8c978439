#include "core/input/augment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>

namespace gd {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

double unit_uniform(std::uint64_t key) { return static_cast<double>(splitmix64(key) >> 11) * 0x1.0p-53; }

AugmentParams draw_augment(const AugmentRanges& r, std::uint64_t seed, std::uint64_t epoch, std::uint64_t sample) {
  std::uint64_t key = splitmix64(seed ^ splitmix64(epoch * 0x100000001B3ull ^ splitmix64(sample)));
  auto u = [&](int k) { return static_cast<float>(unit_uniform(key + static_cast<std::uint64_t>(k))) * 2.f - 1.f; };
  return {1.f + r.contrast * u(1), r.brightness * u(2), 1.f + r.gamma * u(3)};
}

void augment_into(const std::uint8_t* p, std::size_t n, const AugmentParams& a, const nn::InputSpec& spec,
                  float* scratch, float* out) {
  // One lookup table per image: 256 entries instead of n pow() calls.
  std::array<float, 256> lut;
  const bool identity = a.contrast == 1.f && a.brightness == 0.f && a.gamma == 1.f;
  for (int v = 0; v < 256; ++v) {
    float x = std::clamp(a.contrast * (v / 255.f - 0.5f) + 0.5f + a.brightness, 0.f, 1.f);
    lut[static_cast<std::size_t>(v)] = identity ? static_cast<float>(v) : 255.f * std::pow(x, a.gamma);
  }
  for (std::size_t i = 0; i < n; ++i) scratch[i] = lut[p[i]];
  nn::normalise_values(scratch, n, spec, out);
}

}  // namespace gd
