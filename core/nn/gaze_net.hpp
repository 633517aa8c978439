// The gaze network (Pix2Pix, Isola et al. 2017; docs/method.md, docs/gaze-network.md): a U-Net
// generator from the grayscale frame to a gaze map over the whole frame, and the PatchGAN discriminator
// on (frame, map) pairs that trains it. Defaults: 64 x 128 (H x W) in and out, widths 16-32-64-64-64.
//
// Generator (H, W divisible by 32; "conv" = ZeroPad2D(1) + Conv2D 4x4 stride 2, "up" = ConvTranspose2D
// 4x4 stride 2 padding 1, IN = InstanceNorm2D, LReLU slope 0.2; shapes for the defaults):
//   x (N,1,64,128)
//   enc1 conv 1->16        LReLU          a1 (N,16,32,64)
//   enc2 conv 16->32   IN  LReLU          a2 (N,32,16,32)
//   enc3 conv 32->64   IN  LReLU          a3 (N,64,8,16)
//   enc4 conv 64->64   IN  LReLU          a4 (N,64,4,8)
//   enc5 conv 64->64       ReLU           a5 (N,64,2,4)       the bottleneck (no norm, as Pix2Pix's innermost)
//   dec5 up 64->64     IN  ReLU dropout   u5 (N,64,4,8)
//   dec4 up cat(a4,u5) 128->64 IN ReLU dropout   u4 (N,64,8,16)
//   dec3 up cat(a3,u4) 128->32 IN ReLU    u3 (N,32,16,32)
//   dec2 up cat(a2,u3)  64->16 IN ReLU    u2 (N,16,32,64)
//   dec1 up cat(a1,u2)  32->1  sigmoid    y  (N,1,64,128)  in [0,1]: the gaze map scaled by its max
// Dropout p = 0.5 in training only (identity at inference). 452,417 parameters (1.81 MB) with the default widths.
//
// Discriminator (70x70 PatchGAN shrunk to the CPU: receptive field 46 x 46 input pixels):
//   cat(x, map) (N,2,64,128) -> conv 2->16 LReLU -> conv 16->32 IN LReLU -> conv 32->64 IN LReLU
//   -> ZeroPad2D(1) + Conv2D 4x4 stride 1, 64->1 -> logits (N,1,7,15), one per patch (no sigmoid: the
//   loss takes logits).
//
// Each network owns its parameters (one arena) and its pre-allocated activations; one thread at a time.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/nn/activations.hpp"
#include "core/nn/concat.hpp"
#include "core/nn/conv2d.hpp"
#include "core/nn/conv_transpose2d.hpp"
#include "core/nn/dropout.hpp"
#include "core/nn/gaze_activations.hpp"
#include "core/nn/init.hpp"
#include "core/nn/instance_norm.hpp"
#include "core/nn/pad2d.hpp"

namespace gd::nn {

struct GazeNetConfig {
  int height = 64, width = 128;                      // input and output, H x W
  std::array<int, 5> widths = {16, 32, 64, 64, 64};  // generator encoder channels enc1..enc5
  std::array<int, 3> disc_widths = {16, 32, 64};     // discriminator channels
  bool operator==(const GazeNetConfig&) const = default;
};

// Empty when the config is usable, else what is wrong ("height: expected a multiple of 32 in 32..1024, found 50").
std::string check_gaze_net_config(const GazeNetConfig& c);

class GazeGenerator {
 public:
  static constexpr int levels = 5;
  static constexpr float leaky_slope = 0.2f, dropout_p = 0.5f;
  static constexpr std::uint32_t dropout_stream = static_cast<std::uint32_t>(RngStream::dropout_base) + 0x40;

  // Weights as torch's default initialisation (init.hpp) from init_seed; norms gamma 1, beta 0.
  GazeGenerator(ThreadPool& pool, GazeNetConfig config = {}, std::uint64_t init_seed = 0);
  // Every weight zero (norms too), for a reader that sets them all (gaze_model_from).
  GazeGenerator(ThreadPool& pool, GazeNetConfig config, ZeroWeights);
  GazeGenerator(const GazeGenerator&) = delete;
  GazeGenerator& operator=(const GazeGenerator&) = delete;

  const GazeNetConfig& config() const { return config_; }
  ParameterArena& parameters() { return params_; }
  const ParameterArena& parameters() const { return params_; }
  void set_pool(ThreadPool& pool) { pool_ = &pool; }
  Shape input_shape(int n) const { return {n, 1, config_.height, config_.width}; }

  // {"name": "unet-gaze", "input": [1,H,W], "output": [1,H,W], "widths": [...], "layers": [...]}.
  static nlohmann::json architecture(const GazeNetConfig& config);

  // images (N,1,H,W), normalised as the model's input spec says -> maps (N,1,H,W) in [0,1], valid until
  // the next call. dropout: train (masks keyed by seed, pass = step, sample ids) or deterministic
  // (inference: no dropout). `images` must stay alive until backward().
  ConstTensor forward(ConstTensor images, const DropoutControl& dropout);
  ConstTensor predict(ConstTensor images) { return forward(images, {DropoutMode::deterministic}); }
  // dL/dmaps (N,1,H,W) of the last forward -> parameter gradients ADDED into parameters().grads().
  void backward(ConstTensor dmaps);
  void reserve(int batch);

 private:
  void ensure(int n, bool backward);

  ThreadPool* pool_;
  GazeNetConfig config_;
  ParameterArena params_;
  std::vector<std::unique_ptr<Conv2D>> enc_;               // enc1..enc5
  std::vector<std::unique_ptr<InstanceNorm2D>> enc_norm_;  // enc2..enc4 (index 1..3; 0 and 4 null)
  std::vector<std::unique_ptr<ConvTranspose2D>> dec_;      // index i = dec(i+1): dec1..dec5
  std::vector<std::unique_ptr<InstanceNorm2D>> dec_norm_;  // dec2..dec5 (index 1..4; 0 null)
  Dropout drop5_, drop4_;
  ZeroPad2D pad_{1};
  LeakyReLU lrelu_{leaky_slope};
  ReLU relu_;
  Sigmoid sigmoid_;
  ChannelConcat concat_;

  // Shapes per level i (0..4) for the current batch.
  std::array<Shape, levels> in_shape_{}, enc_shape_{}, cat_shape_{}, dec_out_shape_{};
  int n_ = 0;
  bool backward_ready_ = false;
  ConstTensor images_;
  // Activations: padded encoder inputs, encoder conv outputs, encoder norm outputs, decoder conv outputs,
  // decoder norm outputs, concatenations (cat_[i] is dec(i+1)'s input for i < 4).
  std::array<FloatBuffer, levels> xpad_, econv_, enorm_, dconv_, dnorm_, cat_;
  // Gradients of the same.
  std::array<FloatBuffer, levels> g_xpad_, g_econv_, g_act_, g_dconv_, g_dnorm_, g_cat_, g_skip_;
  FloatBuffer g_in_;
  Tensor t(FloatBuffer& b, Shape s) const { return {b.data(), s}; }
  Tensor activation(int level);  // a(level+1): the encoder output of that level
};

class PatchDiscriminator {
 public:
  static constexpr float leaky_slope = 0.2f;

  PatchDiscriminator(ThreadPool& pool, GazeNetConfig config = {}, std::uint64_t init_seed = 0);
  PatchDiscriminator(const PatchDiscriminator&) = delete;
  PatchDiscriminator& operator=(const PatchDiscriminator&) = delete;

  ParameterArena& parameters() { return params_; }
  const ParameterArena& parameters() const { return params_; }
  Shape output_shape(int n) const;  // (N,1,H/8-1,W/8-1)

  // images (N,1,H,W) and maps (N,1,H,W) -> logits, valid until the next call.
  ConstTensor forward(ConstTensor images, ConstTensor maps);
  // dL/dlogits of the last forward -> parameter gradients ADDED; dmaps (N,1,H,W), when not empty,
  // receives dL/dmaps (overwritten): the generator's adversarial gradient.
  void backward(ConstTensor dlogits, Tensor dmaps);
  // dmaps, bit for bit backward()'s, without the convolutions' weight and bias gradients (the norms'
  // small ones are still added): for the generator's step, where the discriminator is not trained
  // (its gradients are zeroed before its own next step). Those gradients are about half of the
  // discriminator's backward work.
  void backward_maps_only(ConstTensor dlogits, Tensor dmaps);

 private:
  ThreadPool* pool_;
  GazeNetConfig config_;
  ParameterArena params_;
  std::vector<std::unique_ptr<Conv2D>> conv_;          // 4 convolutions
  std::vector<std::unique_ptr<InstanceNorm2D>> norm_;  // after conv 2 and 3 (index 1, 2)
  ZeroPad2D pad_{1};
  LeakyReLU lrelu_{leaky_slope};
  ChannelConcat concat_;
  int n_ = 0;
  bool backward_ready_ = false;
  void backward(ConstTensor dlogits, Tensor dmaps, bool weight_gradients);
  std::array<Shape, 4> in_shape_{}, out_shape_{};
  FloatBuffer pair_, g_pair_, g_image_;
  std::array<FloatBuffer, 4> xpad_, conv_out_, norm_out_, g_xpad_, g_conv_, g_act_;
};

}  // namespace gd::nn
