// Dense (fully connected): y (N,Out) = x (N,In) W^T + b with W (Out,In) and b (Out) as torch's Linear.
// Inputs are (N,In,1,1) (or any (N,C,H,W) with C*H*W = In: the flatten is implicit, in NCHW order);
// outputs are (N,Out,1,1). Forward and dx are parallel over fixed blocks of the batch, dW over fixed
// blocks of output rows (no reduction needed), so results do not depend on the thread count.
#pragma once
#include <string>

#include "core/nn/layer.hpp"

namespace gd::nn {

class Dense : public Layer {
 public:
  // Declares "<name>.weight" (Out,In) and "<name>.bias" (Out).
  Dense(ParameterArena& arena, const std::string& name, int in_features, int out_features);

  std::string_view kind() const override { return "dense"; }
  Shape output_shape(const Shape& in) const override;
  void bind(ParameterArena& arena) override;
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;

  int in_features() const { return in_; }
  int out_features() const { return out_; }
  ParamId weight_id() const { return weight_id_; }
  ParamId bias_id() const { return bias_id_; }

 private:
  int in_, out_;
  ParamId weight_id_, bias_id_;
  float *weight_ = nullptr, *bias_ = nullptr, *dweight_ = nullptr, *dbias_ = nullptr;
};

}  // namespace gd::nn
