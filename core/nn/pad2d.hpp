// Zero padding of the spatial borders, (N,C,H,W) -> (N,C,H+2p,W+2p). With the engine's valid Conv2D it
// makes torch's Conv2d(padding=p) (the gaze network's 4x4 stride-2 convolutions use p = 1), leaving the
// PilotNet convolution kernels untouched. Parameter-free; not in place.
#pragma once
#include "core/nn/layer.hpp"

namespace gd::nn {

class ZeroPad2D : public Layer {
 public:
  explicit ZeroPad2D(int padding);

  std::string_view kind() const override { return "zero_pad2d"; }
  Shape output_shape(const Shape& in) const override { return {in.n, in.c, in.h + 2 * pad_, in.w + 2 * pad_}; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  // din = the centre of dout.
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
  int padding() const { return pad_; }

 private:
  int pad_;
};

}  // namespace gd::nn
