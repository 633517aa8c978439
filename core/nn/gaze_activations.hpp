// The gaze network's element-wise activations: LeakyReLU (the Pix2Pix encoder and discriminator, slope
// 0.2), Tanh and Sigmoid (output activations: the generator ends in a sigmoid, docs/gaze-network.md).
// All may run in place (out == in, din == dout): their backward reads only `out` (and LeakyReLU's sign of
// the output equals the sign of the input for a positive slope).
#pragma once
#include "core/nn/layer.hpp"

namespace gd::nn {

// y = x for x > 0, slope * x otherwise; dx = dy * (x > 0 ? 1 : slope) (torch's choice at the kink x = 0).
class LeakyReLU : public Layer {
 public:
  explicit LeakyReLU(float slope = 0.2f);
  std::string_view kind() const override { return "leaky_relu"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
  float slope() const { return slope_; }

 private:
  float slope_;
};

// y = tanh(x); dx = dy (1 - y^2).
class Tanh : public Layer {
 public:
  std::string_view kind() const override { return "tanh"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
};

// y = 1 / (1 + exp(-x)) (computed without overflow for large |x|); dx = dy y (1 - y).
class Sigmoid : public Layer {
 public:
  std::string_view kind() const override { return "sigmoid"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
};

}  // namespace gd::nn
