// Conv2D: valid (no padding) convolution, square kernel, stride s, weight (Cout,Cin,K,K) and bias (Cout)
// as in torch. By default the direct kernels (kernels/conv_direct: AVX-512 when compiled in);
// im2col + GEMM (kernels/conv2d_gemm) on request. Parallel over the batch: a task is a sample or a group
// of consecutive samples, run with the thread's workspace; weight gradients are summed per slot and the
// slots reduced in order (SlotReduction, slot_reduction.hpp), so results do not depend on the thread count.
#pragma once
#include <deque>
#include <span>
#include <string>
#include <vector>

#include "core/nn/kernels/conv2d_gemm.hpp"
#include "core/nn/kernels/conv_direct.hpp"
#include "core/nn/layer.hpp"
#include "core/nn/slot_reduction.hpp"

namespace gd::nn {

// Which kernels a Conv2D runs: direct (AVX-512 when compiled in, else portable), the portable direct
// kernels, or im2col + Eigen GEMM (the engine before the direct kernels, kept for comparison). The tests
// check all three against the plain-loop reference (core/nn/reference).
enum class ConvKernels { direct, portable, gemm };
// The micro-kernels of direct or portable: AVX-512 when compiled in for direct, the plain loops for portable.
inline kernels::Isa direct_isa(ConvKernels k) {
  return k == ConvKernels::direct ? kernels::Isa::best : kernels::Isa::portable;
}

class Conv2D : public Layer {
 public:
  // Declares "<name>.weight" (Cout,Cin,K,K) and "<name>.bias" (Cout) in the arena.
  Conv2D(ParameterArena& arena, const std::string& name, int in_channels, int out_channels, int kernel, int stride);

  std::string_view kind() const override { return "conv2d"; }
  Shape output_shape(const Shape& in) const override;
  void bind(ParameterArena& arena) override;
  // in (N,Cin,H,W) -> out (N,Cout,(H-K)/s+1,(W-K)/s+1).
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;
  // Row r of out = conv(in[inputs[r]] * masks[r]), masks (rows,1,H,W) multiplying every channel: a
  // dropout's product fused into the phase split (bit for bit the same as forming it first). inputs
  // empty: row r reads in[r]. Direct and portable kernels only (kernels() != gemm).
  void forward_masked(ConstTensor in, std::span<const int> inputs, ConstTensor masks, Tensor out, ThreadPool& pool);
  // backward() of the convolution of in * masks (masks (N,1,H,W), row i of in with mask i), after a
  // forward_masked with inputs 0..N-1; din is the gradient with respect to the product.
  void backward_masked(ConstTensor in, ConstTensor masks, ConstTensor dout, Tensor din, ThreadPool& pool);

  // din alone, bit for bit backward()'s, without the parameters' gradients (a network whose input
  // gradient is wanted but whose weights are not being trained in that pass: the discriminator in the
  // generator's step). With kernels() == gemm this is backward(): the gradients are added as well.
  void backward_input(ConstTensor in, ConstTensor dout, Tensor din, ThreadPool& pool);

  int in_channels() const { return in_channels_; }
  int out_channels() const { return out_channels_; }
  int kernel() const { return kernel_; }
  int stride() const { return stride_; }
  ParamId weight_id() const { return weight_id_; }
  ParamId bias_id() const { return bias_id_; }
  void set_kernels(ConvKernels k) { kernels_ = k; }
  ConvKernels kernels() const { return kernels_; }
  // forward() writes max(0, conv) (the ReLU that follows fused into the store); backward() still takes
  // the gradient with respect to the convolution's output (the caller applies ReLU's backward).
  void set_fused_relu(bool on) { fused_relu_ = on; }

 private:
  kernels::ConvGeometry geometry(const Shape& in) const;
  int group_size(const kernels::ConvGeometry& g, int batch) const;
  struct Workspace {
    FloatBuffer col, tmp, dcol;
    FloatBuffer xph, dyp, dyb, scratch;        // direct kernels
    FloatBuffer masked_row;                    // one input row times its mask
    FloatBuffer pair_xph, pair_row, pair_out;  // two samples side by side (pair_plan)
    FloatBuffer pair_dyp;                      // the same for the input gradient
  };
  void ensure_workspaces(const kernels::ConvGeometry& g, int threads, int group, bool backward);
  const kernels::DirectPlan& plan(const kernels::ConvGeometry& g);
  // The plan for two samples side by side (kernels::split_phases_pair) when that needs at most 80% of
  // the vectors of two single rows (conv3..conv5 of PilotNet: 3 instead of 4); nullptr otherwise.
  // input_gradient: counted in the rows of dx's phases (kernels::pad_output_gradient_pair) instead of
  // the output rows, and at stride 2 taken for any saving.
  const kernels::DirectPlan* pair_plan(const kernels::ConvGeometry& g, bool input_gradient = false);
  // Row r of out = conv(in[inputs[r]] * masks[r]); inputs empty: in[r]; masks nullptr: no mask.
  void forward_direct_rows(ConstTensor in, std::span<const int> inputs, const ConstTensor* masks, Tensor out,
                           ThreadPool& pool);
  // An input-gradient pass's plans and packed weights: p2, the pair plan, where pairs save vectors.
  struct DxPlan {
    const kernels::DirectPlan *p = nullptr, *p2 = nullptr;
    const float *wx = nullptr, *wx2 = nullptr;
  };
  // Packs the weights for plan p (and its pair plan when n >= 2) and sizes the threads' workspaces.
  DxPlan prepare_input_gradient(const kernels::DirectPlan& p, int n, ThreadPool& pool);
  // din of samples [first, first + count): two at a time side by side on x.p2 (each with the bits of
  // its own, kernels::pad_output_gradient_pair), the rest one at a time.
  void input_gradients(const DxPlan& x, kernels::Isa isa, ConstTensor dout, int first, int count, Tensor din,
                       Workspace& ws);
  // masks: none, or the (N,1,H,W) masks that multiply in (backward_masked).
  void backward_direct(ConstTensor in, const ConstTensor* masks, ConstTensor dout, Tensor din, ThreadPool& pool);
  kernels::Isa direct_isa() const { return nn::direct_isa(kernels_); }

  int in_channels_, out_channels_, kernel_, stride_;
  ParamId weight_id_, bias_id_;
  float *weight_ = nullptr, *bias_ = nullptr, *dweight_ = nullptr, *dbias_ = nullptr;
  std::vector<Workspace> workspaces_;  // per thread
  SlotReduction slot_grads_;           // weight and bias gradients per slot
  ConvKernels kernels_ = ConvKernels::direct;
  bool fused_relu_ = false;
  std::deque<kernels::DirectPlan> plans_;  // one per input geometry seen (PilotNet: one, and its pair)
  FloatBuffer packed_w_;                   // weights packed for the direct kernels
  FloatBuffer packed_pair_w_;              // the same for the pair plan
  FloatBuffer packed_pair_dx_;             // the pair plan's input-gradient weights (backward)
};

}  // namespace gd::nn
