#include "core/nn/instance_norm.hpp"

#include <cmath>

#include "core/nn/check.hpp"

namespace gd::nn {

namespace {

// Eight running sums in lanes (one vector of doubles), added in a fixed order at the end: the same
// result on every run and thread count; a single running sum kept the loop scalar.
constexpr int kLanes = 8;

double add_lanes(const double* lane) {
  double total = 0;
  for (int l = 0; l < kLanes; ++l) total += lane[l];
  return total;
}

double sum_double(const float* x, int n) {
  double lane[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int l = 0; l < kLanes; ++l) lane[l] += x[i + l];
  for (; i < n; ++i) lane[i % kLanes] += x[i];
  return add_lanes(lane);
}

double sum_squared_deviation(const float* x, int n, double mean) {
  double lane[kLanes] = {};
  int i = 0;
  for (; i + kLanes <= n; i += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const double d = x[i + l] - mean;
      lane[l] += d * d;
    }
  for (; i < n; ++i) {
    const double d = x[i] - mean;
    lane[i % kLanes] += d * d;
  }
  return add_lanes(lane);
}

}  // namespace

InstanceNorm2D::InstanceNorm2D(ParameterArena& arena, const std::string& name, int channels, float eps)
    : channels_(channels), eps_(eps) {
  GD_CHECK(channels > 0 && eps > 0, "instance_norm sizes");
  gamma_id_ = arena.declare(name + ".weight", {channels}, 1);
  beta_id_ = arena.declare(name + ".bias", {channels}, 1);
}

void InstanceNorm2D::bind(ParameterArena& arena) {
  gamma_ = arena.value(gamma_id_);
  beta_ = arena.value(beta_id_);
  dgamma_ = arena.grad(gamma_id_);
  dbeta_ = arena.grad(beta_id_);
}

void InstanceNorm2D::reset_parameters() {
  GD_CHECK(gamma_ != nullptr, "instance_norm used before bind()");
  for (int c = 0; c < channels_; ++c) {
    gamma_[c] = 1.0f;
    beta_[c] = 0.0f;
  }
}

void InstanceNorm2D::forward(ConstTensor in, Tensor out, ThreadPool& pool) {
  GD_CHECK(gamma_ != nullptr, "instance_norm used before bind()");
  GD_CHECK(in.shape.c == channels_ && out.shape == in.shape, "instance_norm shape");
  GD_CHECK(out.data != in.data, "instance_norm does not run in place");
  const int n = in.shape.n, hw = in.shape.h * in.shape.w;
  mean_.resize(static_cast<std::size_t>(n) * channels_);
  rstd_.resize(mean_.size());
  pool.parallel_for(n, 1, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s)
      for (int c = 0; c < channels_; ++c) {
        const float* x = in.sample(s) + static_cast<std::size_t>(c) * hw;
        float* y = out.sample(s) + static_cast<std::size_t>(c) * hw;
        // Two passes in double: the planes are small, and the variance must not cancel.
        const double mean = sum_double(x, hw) / hw;
        const double sq = sum_squared_deviation(x, hw, mean);
        const double rstd = 1.0 / std::sqrt(sq / hw + eps_);
        const std::size_t k = static_cast<std::size_t>(s) * channels_ + c;
        mean_[k] = static_cast<float>(mean);
        rstd_[k] = static_cast<float>(rstd);
        const float scale = static_cast<float>(rstd) * gamma_[c];
        const float shift = beta_[c] - static_cast<float>(mean) * scale;
        for (int i = 0; i < hw; ++i) y[i] = x[i] * scale + shift;
      }
  });
}

void InstanceNorm2D::backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) {
  GD_CHECK(gamma_ != nullptr, "instance_norm used before bind()");
  GD_CHECK(dout.shape == in.shape && out.shape == in.shape, "instance_norm gradient shape");
  GD_CHECK(din.empty() || din.shape == in.shape, "instance_norm input gradient shape");
  const int n = in.shape.n, hw = in.shape.h * in.shape.w;
  GD_CHECK(mean_.size() == static_cast<std::size_t>(n) * channels_, "instance_norm backward without its forward");
  float* partial = partial_.ensure(static_cast<std::size_t>(n) * 2 * channels_);
  pool.parallel_for(n, 1, [&](int begin, int end, int) {
    for (int s = begin; s < end; ++s)
      for (int c = 0; c < channels_; ++c) {
        const std::size_t k = static_cast<std::size_t>(s) * channels_ + c;
        const float* x = in.sample(s) + static_cast<std::size_t>(c) * hw;
        const float* dy = dout.sample(s) + static_cast<std::size_t>(c) * hw;
        const float mean = mean_[k], rstd = rstd_[k];
        double sum_dy = 0, sum_dy_xhat = 0;
        for (int i = 0; i < hw; ++i) {
          sum_dy += dy[i];
          sum_dy_xhat += static_cast<double>(dy[i]) * ((x[i] - mean) * rstd);
        }
        partial[static_cast<std::size_t>(s) * 2 * channels_ + c] = static_cast<float>(sum_dy_xhat);
        partial[static_cast<std::size_t>(s) * 2 * channels_ + channels_ + c] = static_cast<float>(sum_dy);
        if (din.empty()) continue;
        // dx = rstd * gamma * (dy - mean(dy) - xhat * mean(dy * xhat))
        float* dx = din.sample(s) + static_cast<std::size_t>(c) * hw;
        const float g = gamma_[c] * rstd;
        const float mean_dy = static_cast<float>(sum_dy / hw), mean_dy_xhat = static_cast<float>(sum_dy_xhat / hw);
        for (int i = 0; i < hw; ++i) dx[i] = g * (dy[i] - mean_dy - (x[i] - mean) * rstd * mean_dy_xhat);
      }
  });
  for (int s = 0; s < n; ++s)
    for (int c = 0; c < channels_; ++c) {
      dgamma_[c] += partial[static_cast<std::size_t>(s) * 2 * channels_ + c];
      dbeta_[c] += partial[static_cast<std::size_t>(s) * 2 * channels_ + channels_ + c];
    }
}

}  // namespace gd::nn
