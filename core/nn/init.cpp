#include "core/nn/init.hpp"

#include <cmath>

#include "core/nn/check.hpp"
#include "core/nn/counter_rng.hpp"

namespace gd::nn {

void init_uniform_fan_in(ParameterArena& arena, std::uint64_t seed) {
  GD_CHECK(arena.allocated(), "init before allocate()");
  const PhiloxKey key = philox_key(seed);
  const auto& entries = arena.entries();
  for (std::size_t e = 0; e < entries.size(); ++e) {
    const ParamInfo& info = entries[e];
    const float bound = static_cast<float>(1.0 / std::sqrt(static_cast<double>(info.fan_in)));
    float* v = arena.value({static_cast<int>(e)});
    for (std::size_t i = 0; i < info.count; i += 4) {
      PhiloxCounter r = philox4x32_10({static_cast<std::uint32_t>(i / 4), static_cast<std::uint32_t>(e), 0u,
                                       static_cast<std::uint32_t>(RngStream::weight_init)},
                                      key);
      for (std::size_t j = 0; j < 4 && i + j < info.count; ++j) v[i + j] = bound * (2.0f * uniform01(r[j]) - 1.0f);
    }
  }
}

}  // namespace gd::nn
