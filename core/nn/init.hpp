// Seeded weight initialisation as torch's default for Conv2d and Linear (kaiming_uniform_ with
// a = sqrt(5) for weights, and the matching bias rule): every parameter ~ U(-1/sqrt(fan_in), 1/sqrt(fan_in)).
// The values come from Philox keyed by (seed, parameter index, element): the same seed gives the same
// network on every machine.
#pragma once
#include <cstdint>

#include "core/nn/parameters.hpp"

namespace gd::nn {

// Selects a network constructor that leaves every weight zero instead of initialising it: for a
// model reader, which sets every weight from the file (seeded values would be computed only to be
// overwritten).
struct ZeroWeights {
  explicit ZeroWeights() = default;
};
inline constexpr ZeroWeights zero_weights{};

void init_uniform_fan_in(ParameterArena& arena, std::uint64_t seed);

}  // namespace gd::nn
