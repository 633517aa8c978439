// Element-wise (inverted) dropout for the gaze network's decoder (Pix2Pix's dropout 0.5 in the deepest
// decoder layers). Training (DropoutMode::train or mc): each element is kept with probability 1 - p and
// scaled by 1/(1 - p), y = x * m with m in {0, 1/(1-p)}; the uniform of element i comes from Philox keyed
// by seed with counter (i/4, sample id, pass, stream), so a mask repeats bit for bit whatever the thread
// count or batch. Inference (DropoutMode::deterministic): the identity (the expected value of training),
// so an estimated map is a deterministic function of the frame. Frozen: the mask set beforehand (tests).
// May run in place.
#pragma once
#include <cstdint>

#include "core/nn/layer.hpp"
#include "core/nn/modulated_dropout.hpp"

namespace gd::nn {

class Dropout : public Layer {
 public:
  Dropout(float p, std::uint32_t stream);

  std::string_view kind() const override { return "dropout"; }
  Shape output_shape(const Shape& in) const override { return in; }
  // The mode, seed, pass (the optimizer step) and sample ids of the following forward calls.
  void configure(const DropoutControl& control) { control_ = control; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  // din = dout * m of the last forward (dout itself at inference).
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;

  float p() const { return p_; }
  // m of the last training forward (same shape as its input), or the mask frozen mode applies.
  ConstTensor mask() const { return mask_view_; }
  Tensor frozen_mask(Shape shape);

 private:
  float p_;
  std::uint32_t stream_;
  DropoutControl control_;
  FloatBuffer mask_;
  Tensor mask_view_;
  bool masked_ = false;  // the last forward applied a mask
};

}  // namespace gd::nn
