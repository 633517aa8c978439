#include "core/nn/gaze_loss.hpp"

#include <algorithm>
#include <cmath>

#include "core/nn/check.hpp"

namespace gd::nn {

double l1_loss(ConstTensor y, const float* target, Tensor dy, float weight) {
  GD_CHECK(dy.empty() || dy.size() == y.size(), "l1_loss gradient shape");
  const std::size_t n = y.size();
  if (n == 0) return 0;
  const float g = weight / static_cast<float>(n);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float e = y.data[i] - target[i];
    sum += std::abs(e);
    if (!dy.empty()) dy.data[i] = e > 0.0f ? g : e < 0.0f ? -g : 0.0f;
  }
  return sum / static_cast<double>(n);
}

double bce_with_logits_loss(ConstTensor z, float label, Tensor dz, float weight) {
  GD_CHECK(dz.empty() || dz.size() == z.size(), "bce_with_logits_loss gradient shape");
  GD_CHECK(label == 0.0f || label == 1.0f, "bce_with_logits_loss label 0 or 1");
  const std::size_t n = z.size();
  if (n == 0) return 0;
  const float g = weight / static_cast<float>(n);
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const float v = z.data[i];
    const float e = std::exp(-std::abs(v));
    sum += static_cast<double>(std::max(v, 0.0f) - v * label) + std::log1p(static_cast<double>(e));
    if (!dz.empty()) {
      const float s = v >= 0.0f ? 1.0f / (1.0f + e) : e / (1.0f + e);
      dz.data[i] = g * (s - label);
    }
  }
  return sum / static_cast<double>(n);
}

}  // namespace gd::nn
