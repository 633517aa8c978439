// Modulated dropout (Chen et al. 2019, Algorithm 1; docs/method.md) and its keep-probability maps.
//
// For features F (N,C,H,W) and a keep map K (N,1,H,W) per sample:
//   train / mc:     U ~ U(0,1) of shape (N,1,H,W), M = (K > U), F * M  (one mask for all C channels of a
//                   sample, no 1/K rescaling); mc is train at test time, a fresh mask per pass.
//   deterministic:  F * K   (the paper's test-time approximation).
//   frozen:         F * M with the mask M set beforehand (gradient checks, golden tests).
// U of pixel p comes from Philox4x32-10 keyed by seed, with counter (p/4, sample, pass, stream): the
// mask is a pure function of (seed, stream, pass, sample, pixel), bit for bit the same whatever the
// thread count or the batch the sample is in.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "core/nn/counter_rng.hpp"
#include "core/nn/layer.hpp"

namespace gd::nn {

enum class DropoutMode { train, deterministic, mc, frozen };

struct DropoutControl {
  DropoutMode mode = DropoutMode::deterministic;
  std::uint64_t seed = 0;
  // train: the optimizer step (a fresh mask per step); mc: the pass index t.
  std::uint32_t pass = 0;
  // Per sample of the batch, the id that keys its mask (e.g. a frame index); nullptr = the row index.
  const std::uint32_t* sample_ids = nullptr;
};

// Per sample: expected = 1 - mean(K); realised = the fraction of pixels dropped (1 - mean(M)) in
// train, mc and frozen modes, and equal to expected in deterministic mode (no mask is drawn).
struct DropRate {
  float expected = 0, realised = 0;
};

// One output row of a dropout call: the input sample and keep map it reads and the key of its mask.
struct DropoutRow {
  int input = 0, keep = 0;
  std::uint32_t pass = 0, sample = 0;
};

// K = (1-dp) + dp * (R - min R) / (max R - min R + 1e-8), R = cv::resize(gaze, (width, height),
// INTER_LINEAR), min and max over R. gaze: CV_32FC1, any size, not empty. Writes height*width floats.
// A constant gaze map gives K = 1-dp everywhere (uniform dropout).
void keep_map_from_gaze(const cv::Mat& gaze, float dp, int height, int width, float* keep);
// K = 1-dp everywhere (the `uniform` variant without a map).
void constant_keep_map(float dp, int height, int width, float* keep);

// The uniforms U of one mask: u[p] for pixels [0, count), as the layer draws them.
void dropout_uniforms(std::uint64_t seed, std::uint32_t stream, std::uint32_t pass, std::uint32_t sample, int count,
                      float* u);

class ModulatedDropout : public Layer {
 public:
  // stream: keeps the masks of different dropout layers of one network independent.
  explicit ModulatedDropout(std::uint32_t stream) : stream_(stream) {}

  std::string_view kind() const override { return "modulated_dropout"; }
  Shape output_shape(const Shape& in) const override { return in; }
  std::uint32_t stream() const { return stream_; }

  // in (N,C,H,W), keep (N,1,H,W) -> out (N,C,H,W). out may be in (in place).
  void forward(ConstTensor in, ConstTensor keep, Tensor out, const DropoutControl& control, ThreadPool& pool);
  // The general form: out row r = in[rows[r].input] * mask(keep[rows[r].keep], rows[r].pass, rows[r].sample).
  // MC dropout uses it to run T passes of one stored input without copying it T times.
  void forward_rows(ConstTensor in, ConstTensor keep, std::span<const DropoutRow> rows, Tensor out, DropoutMode mode,
                    std::uint64_t seed, ThreadPool& pool);
  // forward_rows without the product: draws the rows' masks (multiplier()) and drop rates only, for a
  // consumer that applies them itself (Conv2D::forward_masked).
  void draw_rows(ConstTensor keep, std::span<const DropoutRow> rows, DropoutMode mode, std::uint64_t seed,
                 ThreadPool& pool);
  // din = dout * (M or K of the last forward), per channel. din may be dout (in place).
  void backward(ConstTensor dout, Tensor din, ThreadPool& pool) const;
  // The same and the backward of the ReLU before this layer in one pass (one pass over the
  // feature map less): din = relu_out > 0 ? dout * (M or K) : 0, relu_out being the ReLU's output (this
  // layer's input). Bit for bit backward() followed by ReLU::backward. din may be dout.
  void backward_through_relu(ConstTensor dout, ConstTensor relu_out, Tensor din, ThreadPool& pool) const;

  // Layer interface: forward with the keep map and control of the last configure().
  void configure(ConstTensor keep, const DropoutControl& control);
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override;
  void backward(ConstTensor in, ConstTensor out, ConstTensor dout, Tensor din, ThreadPool& pool) override;

  // (rows,1,H,W): M (0/1) after train/mc/frozen, K after deterministic.
  ConstTensor multiplier() const { return multiplier_view_; }
  // The mask that DropoutMode::frozen applies; shape (N,1,H,W). Filled by the caller or left from the
  // last train/mc forward (frozen then repeats that mask exactly).
  Tensor frozen_mask(Shape mask_shape);
  std::span<const DropRate> drop_rates() const {
    return {rates_.data(), static_cast<std::size_t>(multiplier_view_.shape.n)};
  }

 private:
  // The mask and drop rate of one row (r of rows) into multiplier_view_ and rates_.
  void draw_row(int r, const DropoutRow& row, ConstTensor keep, DropoutMode mode, std::uint64_t seed);
  // Sizes multiplier_view_ and rates_ for n rows of (h, w) (frozen: checks the caller's mask).
  void prepare_rows(int n, int h, int w, DropoutMode mode);
  // dout times the mask, zero where relu_out is not positive (when given).
  void backward_masked(ConstTensor dout, const ConstTensor* relu_out, Tensor din, ThreadPool& pool) const;
  std::uint32_t stream_;
  FloatBuffer multiplier_;
  Tensor multiplier_view_;
  std::vector<DropRate> rates_;
  std::vector<DropoutRow> rows_;
  ConstTensor configured_keep_;
  DropoutControl configured_control_;
};

}  // namespace gd::nn
