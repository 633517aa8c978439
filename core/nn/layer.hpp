// The layer interface of the NN engine. A layer maps a batch (N,C,H,W) to a batch; its parameters
// live in a ParameterArena (declared at construction, bound after the arena is allocated).
//
// Conventions (llm.c style):
// - forward(in, out): out must be pre-allocated with output_shape(in.shape). Nothing is allocated
//   per call once a layer has seen its largest batch (workspaces are grow-only).
// - backward(in, out, dout, din): `in` and `out` are the tensors of the last forward; the layer
//   ADDS dL/dparameters into the arena's gradient arena (so several backward passes accumulate and
//   ParameterArena::zero_grad() is the one call that clears them) and WRITES dL/din into din
//   (overwrites; a chain needs no zeroing of activation gradients). din.data == nullptr skips the
//   input gradient (the first layer of a network).
// - Layers that allow in-place operation (out == in, din == dout) say so.
#pragma once
#include <string_view>

#include "core/nn/parameters.hpp"
#include "core/nn/tensor.hpp"
#include "core/nn/thread_pool.hpp"

namespace gd::nn {

class Layer {
 public:
  virtual ~Layer() = default;
  virtual std::string_view kind() const = 0;
  virtual Shape output_shape(const Shape& in) const = 0;
  // Takes the views of this layer's parameters from the (allocated) arena. No-op without parameters.
  virtual void bind(ParameterArena&) {}
  virtual void forward(ConstTensor in, Tensor out, ThreadPool& pool) = 0;
  virtual void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) = 0;
};

}  // namespace gd::nn
