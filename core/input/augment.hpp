// Online augmentation of contrast, brightness and gamma (as the paper), drawn per (seed, epoch,
// sample) so that a run repeats exactly; applied to the prepared 8-bit input and written out
// normalised by the model's rule (core/nn/input_spec.hpp).
#pragma once
#include <cstdint>

#include "core/nn/input_spec.hpp"

namespace gd {

struct AugmentRanges {
  float contrast = 0.3f;     // factor in [1 - c, 1 + c] around mid-gray
  float brightness = 0.15f;  // offset in [-b, b] of the unit range
  float gamma = 0.3f;        // exponent in [1 - g, 1 + g]
};

struct AugmentParams {
  float contrast = 1, brightness = 0, gamma = 1;
};

AugmentParams draw_augment(const AugmentRanges& r, std::uint64_t seed, std::uint64_t epoch, std::uint64_t sample);
// v = 255 * clamp(contrast * (p/255 - 0.5) + 0.5 + brightness, 0, 1) ^ gamma, then normalised.
// `scratch` holds n floats. Identity parameters give exactly normalise_pixels.
void augment_into(const std::uint8_t* pixels, std::size_t n, const AugmentParams& a, const nn::InputSpec& spec,
                  float* scratch, float* out);

// A small counter-based generator (splitmix64) for reproducible per-sample draws.
std::uint64_t splitmix64(std::uint64_t x);
double unit_uniform(std::uint64_t key);  // in [0, 1)

}  // namespace gd
