// PilotNet-gray with gaze-modulated dropout (docs/method.md):
//   input (N,1,66,200)
//   conv1 24@5x5 s2 -> ReLU -> MD1        (N,24,31,98)   keep map (N,1,31,98)
//   conv2 36@5x5 s2 -> ReLU -> MD2        (N,36,14,47)   keep map (N,1,14,47)
//   conv3 48@5x5 s2 -> ReLU               (N,48,5,22)
//   conv4 64@3x3    -> ReLU               (N,64,3,20)
//   conv5 64@3x3    -> ReLU               (N,64,1,18) -> flatten 1152
//   fc1 100 -> ReLU -> fc2 50 -> ReLU -> fc3 10 -> ReLU -> fc4 1   steering in degrees
// 251,019 parameters in one arena, named as torch would ("conv1.weight" (24,1,5,5), "fc1.weight"
// (100,1152), ...). Activations and gradients are pre-allocated and reused (grow-only). A network is
// used by one thread at a time (its buffers are its own); it runs its layers on its ThreadPool.
#pragma once
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "core/nn/activations.hpp"
#include "core/nn/conv2d.hpp"
#include "core/nn/dense.hpp"
#include "core/nn/init.hpp"
#include "core/nn/modulated_dropout.hpp"

namespace gd::nn {

struct PilotNetBatch {
  ConstTensor images;  // (N,1,66,200), normalised as the model's input spec says
  ConstTensor keep1;   // (N,1,31,98) keep probabilities of MD1
  ConstTensor keep2;   // (N,1,14,47) keep probabilities of MD2
};

struct McOptions {
  int passes = 50;  // T
  std::uint64_t seed = 0;
  const std::uint32_t* sample_ids = nullptr;  // per image, keys its masks (e.g. frame index); nullptr = 0..N-1
  int rows_per_batch = 64;                    // (image, pass) rows per batched forward of the tail
};

class PilotNet {
 public:
  static constexpr Shape input_shape{1, 1, 66, 200};
  static constexpr Shape keep1_shape{1, 1, 31, 98};
  static constexpr Shape keep2_shape{1, 1, 14, 47};
  static constexpr std::uint32_t md1_stream = static_cast<std::uint32_t>(RngStream::dropout_base) + 1;
  static constexpr std::uint32_t md2_stream = static_cast<std::uint32_t>(RngStream::dropout_base) + 2;
  static constexpr std::size_t parameter_count = 251019;

  // Weights initialised as torch's default (init.hpp) from init_seed. The pool must outlive the network.
  explicit PilotNet(ThreadPool& pool, std::uint64_t init_seed = 0);
  // Every weight zero, for a reader that sets them all (driving_model_from).
  PilotNet(ThreadPool& pool, ZeroWeights);
  PilotNet(PilotNet&&) = default;

  ParameterArena& parameters() { return params_; }
  const ParameterArena& parameters() const { return params_; }
  ThreadPool& pool() { return *pool_; }
  void set_pool(ThreadPool& pool) { pool_ = &pool; }

  // {"name": "pilotnet-gray", "input": [1,66,200], "layers": [...]} as the model file stores it.
  static nlohmann::json architecture();

  // Sizes every activation, gradient and workspace for batches up to `batch` (optional: forward grows
  // them on first use; after that nothing is allocated outside Eigen's GEMM packing).
  void reserve(int batch);

  // Forward over the batch with dropout as `dropout` says (train: masks from (seed, pass, sample);
  // deterministic: F*K; frozen: the masks in md1()/md2().frozen_mask()). Returns y (N,1,1,1), valid
  // until the next call. The batch's tensors must stay alive until backward().
  ConstTensor forward(const PilotNetBatch& batch, const DropoutControl& dropout);
  // The deterministic forward (F*K at both dropout layers).
  ConstTensor predict(const PilotNetBatch& batch) { return forward(batch, {DropoutMode::deterministic}); }
  // dL/dy (N,1,1,1) of the last forward -> parameter gradients ADDED into parameters().grads().
  void backward(ConstTensor dloss_dy);

  // MC dropout: conv1 + ReLU (everything before MD1) runs once per image, then T = options.passes
  // passes of MD1 .. fc4 run in batches of rows_per_batch (image, pass) rows with fresh masks keyed by
  // (seed, pass t, sample id). samples (N*T): samples[i*T + t] = y of image i in pass t.
  void mc_forward(const PilotNetBatch& batch, const McOptions& options, std::span<float> samples);

  ModulatedDropout& md1() { return md1_; }
  ModulatedDropout& md2() { return md2_; }
  const ModulatedDropout& md1() const { return md1_; }
  const ModulatedDropout& md2() const { return md2_; }
  // Row r of the last forward: the mean of MD1's and MD2's drop rates (DropRate).
  DropRate drop_rate(int row) const;

  // The layers, in order (for the benchmarks, which choose each conv layer's kernels and time layers alone).
  // conv(0..4) = conv1..conv5, dense(0..3) = fc1..fc4.
  Conv2D& conv(int i);
  Dense& dense(int i);

 private:
  void ensure(int rows, bool backward);
  void bind_all();
  // MD2 .. fc4 over `rows` rows of a2_, MD2 as `rows2` says. fuse_md2: conv3 applies MD2's mask
  // itself and d2_ is not written.
  void forward_after_conv2(int rows, ConstTensor keep2, std::span<const DropoutRow> rows2, DropoutMode mode,
                           std::uint64_t seed, bool fuse_md2 = false);

  ThreadPool* pool_;
  ParameterArena params_;
  Conv2D conv1_, conv2_, conv3_, conv4_, conv5_;
  Dense fc1_, fc2_, fc3_, fc4_;
  ReLU relu_;
  ModulatedDropout md1_{md1_stream}, md2_{md2_stream};

  // Activations (rows,...): a1 conv1+ReLU, d1 MD1, a2 conv2+ReLU, d2 MD2, a3..a5, f1..f3, y (d1 and d2
  // only where the masks are not fused into conv2 and conv3, i.e. with the GEMM kernels).
  FloatBuffer a1_, d1_, a2_, d2_, a3_, a4_, a5_, f1_, f2_, f3_, y_;
  // Gradients: g1 (of d1, then of a1, in place), g2 (of d2 then a2), g3..g5, gf1..gf3.
  FloatBuffer g1_, g2_, g3_, g4_, g5_, gf1_, gf2_, gf3_;
  FloatBuffer prefix_;  // MC: conv1 + ReLU of the images
  std::vector<DropoutRow> rows1_, rows2_;
  std::vector<int> mc_inputs_;  // MC: the image of each (image, pass) row
  // The last forward let conv2 (conv3) apply MD1's (MD2's) mask itself: d1_ (d2_) was not written,
  // and backward gives conv2 (conv3) the masks too. Needs the direct kernels on that conv.
  bool fuse_md1_ = false, fuse_md2_ = false;
  int rows_ = 0;
  bool backward_ready_ = false;
  ConstTensor images_;
};

// The keep maps of both dropout layers from one gaze map (CV_32FC1, any size, already cropped like the
// image): keep1 (31*98 floats) and keep2 (14*47 floats), by keep_map_from_gaze.
void pilotnet_keep_maps(const cv::Mat& gaze, float dp, float* keep1, float* keep2);
// Both maps = 1-dp (uniform dropout).
void pilotnet_constant_keep_maps(float dp, float* keep1, float* keep2);

// mean[i] = (1/T) sum_t samples[i*T+t]; variance[i] = (1/T) sum_t (samples[i*T+t] - mean[i])^2 (population
// variance, in the square of the output unit), computed in double.
void mc_statistics(std::span<const float> samples, int passes, std::span<float> mean, std::span<float> variance);

}  // namespace gd::nn
