// Channel concatenation for the U-Net's skip connections (torch.cat([a, b], dim=1)): a (N,Ca,H,W) and
// b (N,Cb,H,W) -> (N,Ca+Cb,H,W), each sample's a channels first. Two inputs, so not a Layer; the backward
// splits dL/dy back into da and db (both overwritten; the caller adds da to the other gradient that
// reaches a skip tensor).
#pragma once
#include "core/nn/tensor.hpp"
#include "core/nn/thread_pool.hpp"

namespace gd::nn {

class ChannelConcat {
 public:
  static Shape output_shape(const Shape& a, const Shape& b);
  void forward(ConstTensor a, ConstTensor b, Tensor out, ThreadPool& pool) const;
  // da or db may be empty (skipped).
  void backward(ConstTensor dout, Tensor da, Tensor db, ThreadPool& pool) const;
};

}  // namespace gd::nn
