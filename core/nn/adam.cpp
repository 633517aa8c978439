#include "core/nn/adam.hpp"

#include <cmath>

#include "core/nn/check.hpp"

namespace gd::nn {

Adam::Adam(const ParameterArena& arena, AdamOptions options) : options_(options), size_(arena.values().size()) {
  GD_CHECK(arena.allocated(), "Adam needs an allocated arena");
  m_.ensure(size_);
  v_.ensure(size_);
}

void Adam::step(ParameterArena& arena) {
  GD_CHECK(arena.values().size() == size_, "Adam used with another arena");
  ++steps_;
  const AdamOptions o = options_;
  const double t = static_cast<double>(steps_);
  const float correction1 = static_cast<float>(1.0 - std::pow(static_cast<double>(o.beta1), t));
  const float sqrt_correction2 = static_cast<float>(std::sqrt(1.0 - std::pow(static_cast<double>(o.beta2), t)));
  const float step_size = o.learning_rate / correction1;
  const float l2 = o.decay == WeightDecay::l2 ? o.weight_decay : 0.0f;
  const float shrink = o.decay == WeightDecay::decoupled ? 1.0f - o.learning_rate * o.weight_decay : 1.0f;
  float* p = arena.values().data();
  const float* g = arena.grads().data();
  float* m = m_.data();
  float* v = v_.data();
  for (std::size_t i = 0; i < size_; ++i) {
    const float gi = g[i] + l2 * p[i];
    m[i] = o.beta1 * m[i] + (1.0f - o.beta1) * gi;
    v[i] = o.beta2 * v[i] + (1.0f - o.beta2) * gi * gi;
    const float denom = std::sqrt(v[i]) / sqrt_correction2 + o.epsilon;
    p[i] = p[i] * shrink - step_size * m[i] / denom;
  }
}

}  // namespace gd::nn
