// Parameter-free layers: ReLU and Flatten. Both may run in place (out == in, din == dout).
#pragma once
#include "core/nn/layer.hpp"

namespace gd::nn {

// y = max(x, 0); dx = dy * (y > 0), i.e. the gradient at the kink x = 0 is 0 (as torch).
class ReLU : public Layer {
 public:
  std::string_view kind() const override { return "relu"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
};

// (N,C,H,W) -> (N,C*H*W,1,1) in NCHW order (torch.flatten(x, 1)); a copy unless it runs in place.
class Flatten : public Layer {
 public:
  std::string_view kind() const override { return "flatten"; }
  Shape output_shape(const Shape& in) const override { return {in.n, static_cast<int>(in.sample_size()), 1, 1}; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
};

}  // namespace gd::nn
