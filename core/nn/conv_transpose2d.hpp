// ConvTranspose2D: torch.nn.ConvTranspose2d(Cin, Cout, K, stride s, padding p) with no output padding,
// weight (Cin,Cout,K,K) and bias (Cout) in torch's layout. in (N,Cin,H,W) -> out (N,Cout,OH,OW) with
// OH = (H-1)s - 2p + K (the gaze network's decoder uses K 4, s 2, p 1: OH = 2H). It is the adjoint of a
// convolution: a GEMM col (Cout*K*K x pixels) = W^T X, then col2im scatters each input pixel's K x K stamp
// into the output (the backward of a convolution's input); the backward is im2col of dy and two GEMMs.
// Parallel over groups of consecutive samples (one GEMM per group, its inputs copied side by side); weight
// gradients are summed per slot and the slots reduced in order (SlotReduction, slot_reduction.hpp), so
// results do not depend on the thread count (as Conv2D).
// A stride-2 forward pass runs on the direct kernels instead (kernels/conv_transposed_direct.hpp), one
// sample per task, where their vectors are at least 3/4 full (the decoder's wide layers; see
// docs/nn-speed.md).
#pragma once
#include <deque>
#include <string>
#include <vector>

#include "core/nn/conv2d.hpp"
#include "core/nn/kernels/conv_transposed_direct.hpp"
#include "core/nn/layer.hpp"
#include "core/nn/slot_reduction.hpp"

namespace gd::nn {

struct ConvTransposeGeometry {
  int in_channels = 1, in_h = 1, in_w = 1, out_channels = 1, kernel = 1, stride = 1, padding = 0;
  int out_h() const { return (in_h - 1) * stride - 2 * padding + kernel; }
  int out_w() const { return (in_w - 1) * stride - 2 * padding + kernel; }
  int pixels() const { return in_h * in_w; }                   // columns per sample
  int rows() const { return out_channels * kernel * kernel; }  // rows of col
  int in_size() const { return in_channels * pixels(); }
  int out_size() const { return out_channels * out_h() * out_w(); }
};

class ConvTranspose2D : public Layer {
 public:
  // Declares "<name>.weight" (Cin,Cout,K,K) and "<name>.bias" (Cout).
  ConvTranspose2D(ParameterArena& arena, const std::string& name, int in_channels, int out_channels, int kernel,
                  int stride, int padding);

  std::string_view kind() const override { return "conv_transpose2d"; }
  Shape output_shape(const Shape& in) const override;
  void bind(ParameterArena& arena) override;
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;

  int in_channels() const { return in_channels_; }
  int out_channels() const { return out_channels_; }
  int kernel() const { return kernel_; }
  int stride() const { return stride_; }
  int padding() const { return padding_; }
  ParamId weight_id() const { return weight_id_; }
  ParamId bias_id() const { return bias_id_; }
  // direct (the default): the direct kernels where they pay, else GEMM; portable: the portable direct
  // kernels for every stride-2 forward pass (for the tests); gemm: always GEMM.
  void set_kernels(ConvKernels k) { kernels_ = k; }

 private:
  ConvTransposeGeometry geometry(const Shape& in) const;
  struct Workspace {
    FloatBuffer x, col, dx;
    FloatBuffer xp, scratch;  // the direct path's padded input and phase rows
  };
  void ensure_workspaces(const ConvTransposeGeometry& g, int threads, int group, bool backward);
  // The direct path's plan for g when it is to be used, else nullptr.
  const kernels::TransposedPlan* direct_plan(const ConvTransposeGeometry& g);
  void forward_direct(const kernels::TransposedPlan& p, ConstTensor in, Tensor out, ThreadPool& pool);

  int in_channels_, out_channels_, kernel_, stride_, padding_;
  ParamId weight_id_, bias_id_;
  float *weight_ = nullptr, *bias_ = nullptr, *dweight_ = nullptr, *dbias_ = nullptr;
  std::vector<Workspace> workspaces_;  // per thread
  ConvKernels kernels_ = ConvKernels::direct;
  std::deque<kernels::TransposedPlan> plans_;  // one per input geometry seen; a deque keeps them in place
  FloatBuffer packed_w_;
  SlotReduction slot_grads_;  // weight and bias gradients per slot
};

}  // namespace gd::nn
