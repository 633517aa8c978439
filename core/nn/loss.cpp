#include "core/nn/loss.hpp"

#include <cmath>

#include "core/nn/check.hpp"

namespace gd::nn {

LossValue mse_loss(ConstTensor y, const float* targets, Tensor dy, long mean_over) {
  GD_CHECK(y.shape.sample_size() == 1, "mse_loss expects one output per sample");
  GD_CHECK(dy.empty() || dy.shape.size() == y.shape.size(), "mse_loss gradient shape");
  const int n = y.shape.n;
  LossValue v;
  if (n == 0) return v;
  const double m = mean_over > 0 ? static_cast<double>(mean_over) : n;
  for (int i = 0; i < n; ++i) {
    const double e = static_cast<double>(y.data[i]) - targets[i];
    v.mse += e * e;
    v.mae += std::abs(e);
    if (!dy.empty()) dy.data[i] = static_cast<float>(2.0 * e / m);
  }
  v.mse /= n;
  v.mae /= n;
  return v;
}

}  // namespace gd::nn
