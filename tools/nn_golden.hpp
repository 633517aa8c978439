// The seeded model of the golden test (tests/data/nn/): the tool nn_golden_model writes it for
// tools/torch_golden.py, and the C++ golden test rebuilds the same networks from the same seeds.
#pragma once
#include <cstdint>

#include "core/nn/driving_model.hpp"

namespace gd::golden {

inline constexpr std::uint64_t follow_seed = 2019, overtake_seed = 2020;

// Both networks "initialised", real-gaze variant, dp 0.7.
nn::DrivingModelInfo model_info();
// The seeded torch-default initialisation with every weight (not bias) scaled by sqrt(6), i.e. He-uniform
// with ReLU gain: with torch's default alone the signal shrinks through the 9 layers until every output
// is the same number, and a golden test on such a network would check little.
nn::PilotNet make_network(nn::ThreadPool& pool, std::uint64_t seed);
// CRC32 of every parameter tensor's float32 bytes, in arena order (no padding): identifies the weights.
std::uint32_t parameter_crc32(const nn::PilotNet& net);

}  // namespace gd::golden
