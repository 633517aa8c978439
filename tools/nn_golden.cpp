#include "tools/nn_golden.hpp"

#include <cmath>

#include "core/util/hash.hpp"

namespace gd::golden {

nn::DrivingModelInfo model_info() {
  nn::DrivingModelInfo info;
  info.variant = nn::DropoutVariant::real;
  info.dp = 0.7f;
  info.follow = {nn::NetworkStatus::initialised, 0, "seed " + std::to_string(follow_seed) + ", weights x sqrt(6)"};
  info.overtake = {nn::NetworkStatus::initialised, 0, "seed " + std::to_string(overtake_seed) + ", weights x sqrt(6)"};
  info.extra = {{"purpose", "golden fixture for tests/nn/test_golden.cpp (tools/torch_golden.py)"}};
  return info;
}

nn::PilotNet make_network(nn::ThreadPool& pool, std::uint64_t seed) {
  nn::PilotNet net(pool, seed);
  auto& a = net.parameters();
  const float gain = std::sqrt(6.0f);
  for (std::size_t i = 0; i < a.entries().size(); ++i) {
    if (a.entries()[i].name.find(".weight") == std::string::npos) continue;
    float* v = a.value({static_cast<int>(i)});
    for (std::size_t k = 0; k < a.entries()[i].count; ++k) v[k] *= gain;
  }
  return net;
}

std::uint32_t parameter_crc32(const nn::PilotNet& net) {
  const auto& a = net.parameters();
  std::uint32_t crc = 0;
  for (std::size_t i = 0; i < a.entries().size(); ++i)
    crc = gd::crc32(a.value({static_cast<int>(i)}), a.entries()[i].count * sizeof(float), crc);
  return crc;
}

}  // namespace gd::golden
