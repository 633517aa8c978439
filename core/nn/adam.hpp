// Adam (Kingma & Ba 2015) over a whole ParameterArena in one flat loop, with torch's defaults
// (lr 1e-3, betas 0.9/0.999, eps 1e-8) and bias correction. Weight decay is off by default; when on,
// it is either decoupled (AdamW, Loshchilov & Hutter: p -= lr*wd*p, torch.optim.AdamW) or L2 (wd*p
// added to the gradient before the moments, torch.optim.Adam's weight_decay).
#pragma once
#include <cstdint>
#include <span>

#include "core/nn/parameters.hpp"

namespace gd::nn {

enum class WeightDecay { none, decoupled, l2 };

struct AdamOptions {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f, beta2 = 0.999f;
  float epsilon = 1e-8f;
  WeightDecay decay = WeightDecay::none;
  float weight_decay = 0.0f;
};

class Adam {
 public:
  // The moments take the arena's layout (same length as its values/gradients).
  explicit Adam(const ParameterArena& arena, AdamOptions options = {});

  // One update from the gradients in the arena: step t += 1, then for every float
  //   g = grad (+ wd*p for l2); m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2;
  //   p -= lr * (m / (1-b1^t)) / (sqrt(v / (1-b2^t)) + eps)  (and p -= lr*wd*p first for decoupled).
  // Does not zero the gradients.
  void step(ParameterArena& arena);

  std::int64_t steps() const { return steps_; }
  AdamOptions& options() { return options_; }
  const AdamOptions& options() const { return options_; }
  std::span<const float> first_moment() const { return {m_.data(), size_}; }
  std::span<const float> second_moment() const { return {v_.data(), size_}; }

 private:
  AdamOptions options_;
  FloatBuffer m_, v_;
  std::size_t size_ = 0;
  std::int64_t steps_ = 0;
};

}  // namespace gd::nn
