// Instance normalisation with affine parameters (torch.nn.InstanceNorm2d(C, affine=True), eps 1e-5):
// per sample n and channel c, y = gamma[c] (x - mean_nc) / sqrt(var_nc + eps) + beta[c], with the mean and
// the biased variance over that channel's H*W pixels. Parameters "<name>.weight" (gamma, init 1) and
// "<name>.bias" (beta, init 0), shape (C).
//
// Why instance and not batch normalisation: the statistics are the sample's own, so training and
// inference compute the same function (there are no running statistics and no inference mode), and a
// frame's estimated gaze map never depends on the frames it was batched with (Pix2Pix itself trains with
// batch 1 and keeps the batch statistics at test time, which is exactly instance normalisation).
#pragma once
#include <string>
#include <vector>

#include "core/nn/layer.hpp"

namespace gd::nn {

class InstanceNorm2D : public Layer {
 public:
  InstanceNorm2D(ParameterArena& arena, const std::string& name, int channels, float eps = 1e-5f);

  std::string_view kind() const override { return "instance_norm"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void bind(ParameterArena& arena) override;
  // Not in place (backward reads the input). Remembers mean and 1/std of each (n, c) for backward.
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
  // Sets gamma = 1, beta = 0 (torch's initialisation); call after the arena's random initialisation.
  void reset_parameters();

  int channels() const { return channels_; }
  float eps() const { return eps_; }

 private:
  int channels_;
  float eps_;
  ParamId gamma_id_, beta_id_;
  float *gamma_ = nullptr, *beta_ = nullptr, *dgamma_ = nullptr, *dbeta_ = nullptr;
  std::vector<float> mean_, rstd_;  // (N*C) of the last forward
  FloatBuffer partial_;             // per sample: dgamma (C) then dbeta (C), reduced in sample order
};

}  // namespace gd::nn
