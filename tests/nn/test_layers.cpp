// Every layer of the engine against its plain-loop reference (core/nn/reference) and against central
// differences, as a table of cases (ggml's test-backend-ops): one struct per case, one loop.
//   1. forward: fast path vs the double reference, normalised MSE;
//   2. backward: fast input/parameter gradients vs the reference backward, normalised MSE;
//   3. gradients vs central differences of L = sum(r * y) (r fixed random) computed with the double
//      reference forward: per coordinate for small shapes, along random directions for large ones;
//   4. parameter gradients accumulate (two backward passes give exactly twice one);
//   5. the result does not depend on the thread count (1 vs 2 threads, bit for bit).
// Every conv case runs with each kernel set of Conv2D (ConvKernels): the direct kernels as built
// (AVX-512 under -march=native on an AVX-512 machine), the portable direct kernels, and im2col + GEMM.
// The gaze network's layers (transposed convolution, zero padding, instance norm, leaky ReLU, tanh,
// sigmoid, decoder dropout, the skip concatenation) are cases of the same table, with their references
// in core/nn/reference/reference_gaze_layers.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/nn/activations.hpp"
#include "core/nn/concat.hpp"
#include "core/nn/conv2d.hpp"
#include "core/nn/conv_transpose2d.hpp"
#include "core/nn/dense.hpp"
#include "core/nn/dropout.hpp"
#include "core/nn/gaze_activations.hpp"
#include "core/nn/instance_norm.hpp"
#include "core/nn/kernels/conv_direct.hpp"
#include "core/nn/modulated_dropout.hpp"
#include "core/nn/pad2d.hpp"
#include "core/nn/reference/reference_gaze_layers.hpp"
#include "core/nn/reference/reference_layers.hpp"
#include "tests/nn/nn_test_support.hpp"

using namespace gd::nn;
using gd::nn::test::dot;
using gd::nn::test::nmse;
using gd::nn::test::random_vector;

namespace {

enum class Op {
  conv,
  dense,
  relu,
  flatten,
  dropout_frozen,
  dropout_deterministic,
  // the gaze network's
  conv_transpose,
  pad,
  instance_norm,
  leaky_relu,
  tanh,
  sigmoid,
  dropout_train,
  concat
};

struct LayerCase {
  std::string name;
  Op op;
  Shape in;
  int out = 0, k = 0, stride = 1;  // conv: out channels, kernel size, stride; dense: out features; concat: Ca
  int coords = 12;                 // per-coordinate finite differences per tensor (0: directions only)
  double max_nmse = 1e-10;
  int pad = 0;  // conv_transpose and pad: the padding
  ConvKernels kernels = ConvKernels::direct;
};

constexpr float leaky_slope = 0.2f, dropout_p = 0.5f;

// The concatenation as a one-input layer for the table: the input (N, Ca+Cb, H, W) holds a (N,Ca,H,W)
// followed by b (N,Cb,H,W) in memory (not per sample), so the output is a real permutation of it.
class ConcatAsLayer : public Layer {
 public:
  explicit ConcatAsLayer(int ca) : ca_(ca) {}
  std::string_view kind() const override { return "concat"; }
  Shape output_shape(const Shape& in) const override { return in; }
  void forward(ConstTensor in, Tensor out, ThreadPool& pool) override {
    auto [a, b] = parts(in.shape);
    concat_.forward({in.data, a}, {in.data + a.size(), b}, out, pool);
  }
  void backward(ConstTensor in, ConstTensor, ConstTensor dout, Tensor din, ThreadPool& pool) override {
    auto [a, b] = parts(in.shape);
    concat_.backward(dout, {din.data, a}, {din.data + a.size(), b}, pool);
  }
  std::pair<Shape, Shape> parts(const Shape& s) const { return {{s.n, ca_, s.h, s.w}, {s.n, s.c - ca_, s.h, s.w}}; }

 private:
  int ca_;
  ChannelConcat concat_;
};

void PrintTo(const LayerCase& c, std::ostream* os) { *os << c.name << " in " << c.in.str(); }

// One instance of a case: the layer, its arena, the inputs and the dropout multiplier.
struct Instance {
  ParameterArena arena;
  std::unique_ptr<Layer> layer;
  std::vector<float> x, mult;  // mult: the frozen mask or K, (N,1,H,W)
  Shape out_shape;
};

std::unique_ptr<Instance> make(const LayerCase& c, std::uint64_t seed) {
  auto inst = std::make_unique<Instance>();
  switch (c.op) {
    case Op::conv:
      inst->layer = std::make_unique<Conv2D>(inst->arena, "conv", c.in.c, c.out, c.k, c.stride);
      static_cast<Conv2D&>(*inst->layer).set_kernels(c.kernels);
      break;
    case Op::dense:
      inst->layer = std::make_unique<Dense>(inst->arena, "fc", static_cast<int>(c.in.sample_size()), c.out);
      break;
    case Op::relu:
      inst->layer = std::make_unique<ReLU>();
      break;
    case Op::flatten:
      inst->layer = std::make_unique<Flatten>();
      break;
    case Op::dropout_frozen:
    case Op::dropout_deterministic:
      inst->layer = std::make_unique<ModulatedDropout>(7);
      break;
    case Op::conv_transpose:
      inst->layer = std::make_unique<ConvTranspose2D>(inst->arena, "up", c.in.c, c.out, c.k, c.stride, c.pad);
      static_cast<ConvTranspose2D&>(*inst->layer).set_kernels(c.kernels);
      break;
    case Op::pad:
      inst->layer = std::make_unique<ZeroPad2D>(c.pad);
      break;
    case Op::instance_norm:
      inst->layer = std::make_unique<InstanceNorm2D>(inst->arena, "norm", c.in.c);
      break;
    case Op::leaky_relu:
      inst->layer = std::make_unique<LeakyReLU>(leaky_slope);
      break;
    case Op::tanh:
      inst->layer = std::make_unique<Tanh>();
      break;
    case Op::sigmoid:
      inst->layer = std::make_unique<Sigmoid>();
      break;
    case Op::dropout_train:
      inst->layer = std::make_unique<Dropout>(dropout_p, 11);
      break;
    case Op::concat:
      inst->layer = std::make_unique<ConcatAsLayer>(c.out);
      break;
  }
  inst->arena.allocate();
  inst->layer->bind(inst->arena);
  // Parameters and inputs of unit scale; ReLU inputs kept away from the kink.
  auto p = random_vector(inst->arena.values().size(), seed + 1);
  std::copy(p.begin(), p.end(), inst->arena.values().begin());
  inst->x = random_vector(c.in.size(), seed + 2);
  if (c.op == Op::relu || c.op == Op::leaky_relu)
    for (auto& v : inst->x) v = v >= 0 ? v + 0.05f : v - 0.05f;
  if (c.op == Op::tanh || c.op == Op::sigmoid)
    for (auto& v : inst->x) v *= 3.0f;  // into the curved part
  inst->out_shape = inst->layer->output_shape(c.in);
  if (c.op == Op::dropout_train) {
    // Training mode with a fixed (seed, pass, samples) draws the same mask on every forward: draw it once
    // here for the reference, and let the table's forward draw it again.
    auto& d = static_cast<Dropout&>(*inst->layer);
    d.configure({DropoutMode::train, 1234, 3});
    ThreadPool one(1);
    std::vector<float> y(c.in.size());
    d.forward({inst->x.data(), c.in}, {y.data(), c.in}, one);
    inst->mult.assign(d.mask().data, d.mask().data + c.in.size());
  }
  if (c.op == Op::dropout_frozen || c.op == Op::dropout_deterministic) {
    auto& md = static_cast<ModulatedDropout&>(*inst->layer);
    Shape ms{c.in.n, 1, c.in.h, c.in.w};
    inst->mult = random_vector(ms.size(), seed + 3, 0.3f, 1.0f);  // K in [1-dp, 1]
    if (c.op == Op::dropout_frozen) {
      auto u = random_vector(ms.size(), seed + 4, 0.0f, 1.0f);
      for (std::size_t i = 0; i < u.size(); ++i) inst->mult[i] = inst->mult[i] > u[i] ? 1.0f : 0.0f;
      Tensor m = md.frozen_mask(ms);
      std::copy(inst->mult.begin(), inst->mult.end(), m.data);
      md.configure({inst->mult.data(), ms}, {DropoutMode::frozen});
    } else {
      md.configure({inst->mult.data(), ms}, {DropoutMode::deterministic});
    }
  }
  return inst;
}

// The reference forward in double, for the instance's parameters `p` (arena layout) and input x.
std::vector<double> reference_forward(const LayerCase& c, const Instance& inst, const std::vector<double>& p,
                                      const std::vector<double>& x) {
  using namespace gd::nn::reference;
  std::vector<double> y(inst.out_shape.size());
  const Shape s = c.in;
  switch (c.op) {
    case Op::conv: {
      const double* w = p.data() + inst.arena.entries()[0].offset;
      const double* b = p.data() + inst.arena.entries()[1].offset;
      conv2d_forward(x.data(), s.n, s.c, s.h, s.w, w, b, c.out, c.k, c.stride, y.data());
      break;
    }
    case Op::dense: {
      const double* w = p.data() + inst.arena.entries()[0].offset;
      const double* b = p.data() + inst.arena.entries()[1].offset;
      dense_forward(x.data(), s.n, static_cast<int>(s.sample_size()), w, b, c.out, y.data());
      break;
    }
    case Op::relu:
      relu_forward(x.data(), x.size(), y.data());
      break;
    case Op::flatten:
      flatten_forward(x.data(), x.size(), y.data());
      break;
    case Op::dropout_frozen:
    case Op::dropout_deterministic: {
      auto m = gd::nn::test::to_double(inst.mult);
      dropout_apply(x.data(), s.n, s.c, s.h * s.w, m.data(), y.data());
      break;
    }
    case Op::conv_transpose: {
      const double* w = p.data() + inst.arena.entries()[0].offset;
      const double* b = p.data() + inst.arena.entries()[1].offset;
      conv_transpose2d_forward(x.data(), s.n, s.c, s.h, s.w, w, b, c.out, c.k, c.stride, c.pad, y.data());
      break;
    }
    case Op::pad:
      pad2d_forward(x.data(), s.n, s.c, s.h, s.w, c.pad, y.data());
      break;
    case Op::instance_norm: {
      const double* g = p.data() + inst.arena.entries()[0].offset;
      const double* b = p.data() + inst.arena.entries()[1].offset;
      instance_norm_forward(x.data(), s.n, s.c, s.h * s.w, g, b, 1e-5, y.data());
      break;
    }
    case Op::leaky_relu:
      leaky_relu_forward(x.data(), x.size(), static_cast<double>(leaky_slope), y.data());
      break;
    case Op::tanh:
      tanh_forward(x.data(), x.size(), y.data());
      break;
    case Op::sigmoid:
      sigmoid_forward(x.data(), x.size(), y.data());
      break;
    case Op::dropout_train: {
      auto m = gd::nn::test::to_double(inst.mult);
      dropout_forward(x.data(), m.data(), x.size(), y.data());
      break;
    }
    case Op::concat: {
      const std::size_t na = static_cast<std::size_t>(s.n) * c.out * s.h * s.w;
      concat_forward(x.data(), x.data() + na, s.n, c.out, s.c - c.out, s.h * s.w, y.data());
      break;
    }
  }
  return y;
}

// The reference backward: dx and dparams (arena layout) for dy.
void reference_backward(const LayerCase& c, const Instance& inst, const std::vector<double>& p,
                        const std::vector<double>& x, const std::vector<double>& dy, std::vector<double>& dx,
                        std::vector<double>& dp) {
  using namespace gd::nn::reference;
  const Shape s = c.in;
  dx.assign(x.size(), 0);
  dp.assign(p.size(), 0);
  switch (c.op) {
    case Op::conv: {
      const auto& e = inst.arena.entries();
      conv2d_backward(x.data(), s.n, s.c, s.h, s.w, p.data() + e[0].offset, c.out, c.k, c.stride, dy.data(),
                      dp.data() + e[0].offset, dp.data() + e[1].offset, dx.data());
      break;
    }
    case Op::dense: {
      const auto& e = inst.arena.entries();
      dense_backward(x.data(), s.n, static_cast<int>(s.sample_size()), p.data() + e[0].offset, c.out, dy.data(),
                     dp.data() + e[0].offset, dp.data() + e[1].offset, dx.data());
      break;
    }
    case Op::relu:
      relu_backward(x.data(), dy.data(), x.size(), dx.data());
      break;
    case Op::flatten:
      dx = dy;
      break;
    case Op::dropout_frozen:
    case Op::dropout_deterministic: {
      auto m = gd::nn::test::to_double(inst.mult);
      dropout_apply(dy.data(), s.n, s.c, s.h * s.w, m.data(), dx.data());
      break;
    }
    case Op::conv_transpose: {
      const auto& e = inst.arena.entries();
      conv_transpose2d_backward(x.data(), s.n, s.c, s.h, s.w, p.data() + e[0].offset, c.out, c.k, c.stride, c.pad,
                                dy.data(), dp.data() + e[0].offset, dp.data() + e[1].offset, dx.data());
      break;
    }
    case Op::pad:
      pad2d_backward(dy.data(), s.n, s.c, s.h, s.w, c.pad, dx.data());
      break;
    case Op::instance_norm: {
      const auto& e = inst.arena.entries();
      instance_norm_backward(x.data(), s.n, s.c, s.h * s.w, p.data() + e[0].offset, 1e-5, dy.data(),
                             dp.data() + e[0].offset, dp.data() + e[1].offset, dx.data());
      break;
    }
    case Op::leaky_relu:
      leaky_relu_backward(x.data(), dy.data(), x.size(), static_cast<double>(leaky_slope), dx.data());
      break;
    case Op::tanh:
      tanh_backward(x.data(), dy.data(), x.size(), dx.data());
      break;
    case Op::sigmoid:
      sigmoid_backward(x.data(), dy.data(), x.size(), dx.data());
      break;
    case Op::dropout_train: {
      auto m = gd::nn::test::to_double(inst.mult);
      dropout_forward(dy.data(), m.data(), dy.size(), dx.data());
      break;
    }
    case Op::concat: {
      const std::size_t na = static_cast<std::size_t>(s.n) * c.out * s.h * s.w;
      concat_backward(dy.data(), s.n, c.out, s.c - c.out, s.h * s.w, dx.data(), dx.data() + na);
      break;
    }
  }
}

// clang-format off
const LayerCase base_cases[] = {
    // PilotNet's shapes (batch 2), then odd shapes that exercise sample groups and remainders.
    {.name = "conv1_pilotnet", .op = Op::conv, .in = {2, 1, 66, 200}, .out = 24, .k = 5, .stride = 2, .coords = 0},
    {.name = "conv2_pilotnet", .op = Op::conv, .in = {2, 24, 31, 98}, .out = 36, .k = 5, .stride = 2, .coords = 0},
    {.name = "conv3_pilotnet", .op = Op::conv, .in = {3, 36, 14, 47}, .out = 48, .k = 5, .stride = 2, .coords = 0},
    {.name = "conv4_pilotnet", .op = Op::conv, .in = {5, 48, 5, 22}, .out = 64, .k = 3, .stride = 1, .coords = 0},
    {.name = "conv5_pilotnet", .op = Op::conv, .in = {7, 64, 3, 20}, .out = 64, .k = 3, .stride = 1, .coords = 0},
    {.name = "conv_small_k3s1", .op = Op::conv, .in = {3, 2, 9, 11}, .out = 4, .k = 3, .stride = 1},
    {.name = "conv_small_k5s2", .op = Op::conv, .in = {5, 3, 12, 13}, .out = 6, .k = 5, .stride = 2},
    {.name = "conv_batch1_k2s3", .op = Op::conv, .in = {1, 2, 8, 10}, .out = 3, .k = 2, .stride = 3},
    {.name = "conv_grouped_many", .op = Op::conv, .in = {37, 2, 5, 6}, .out = 3, .k = 3, .stride = 1},
    // Shapes for the direct kernels' blocking: a row of 5 vectors (chunks 4 + 1) and an input-gradient
    // row of 5; a 7x7 kernel (weight-gradient column blocks 4 + 3) with stride 3 and 29 output channels
    // (a partial channel block); a 1x1 kernel; unused input columns (W - K not a multiple of s).
    {.name = "conv_wide_k3s2", .op = Op::conv, .in = {2, 3, 9, 150}, .out = 5, .k = 3, .stride = 2, .coords = 4},
    {.name = "conv_k7s3_cout29", .op = Op::conv, .in = {2, 2, 16, 23}, .out = 29, .k = 7, .stride = 3, .coords = 4},
    {.name = "conv_k1s1", .op = Op::conv, .in = {2, 5, 4, 4}, .out = 3, .k = 1, .stride = 1},
    {.name = "conv_k2s3_unused_columns", .op = Op::conv, .in = {2, 3, 9, 12}, .out = 17, .k = 2, .stride = 3},
    // The gaze network's encoder convolutions (4x4 stride 2 on a zero-padded input).
    {.name = "conv_gaze_enc1", .op = Op::conv, .in = {2, 1, 66, 130}, .out = 16, .k = 4, .stride = 2, .coords = 4},
    {.name = "conv_gaze_enc3", .op = Op::conv, .in = {3, 32, 18, 34}, .out = 64, .k = 4, .stride = 2, .coords = 4},
    {.name = "conv_gaze_disc_s1", .op = Op::conv, .in = {2, 64, 10, 18}, .out = 1, .k = 4, .stride = 1, .coords = 4},
    {.name = "fc1_pilotnet", .op = Op::dense, .in = {4, 64, 1, 18}, .out = 100, .coords = 0},
    {.name = "fc2_pilotnet", .op = Op::dense, .in = {4, 100, 1, 1}, .out = 50},
    {.name = "fc3_pilotnet", .op = Op::dense, .in = {4, 50, 1, 1}, .out = 10},
    {.name = "fc4_pilotnet", .op = Op::dense, .in = {64, 10, 1, 1}, .out = 1},
    {.name = "dense_small", .op = Op::dense, .in = {3, 7, 1, 1}, .out = 5},
    {.name = "relu", .op = Op::relu, .in = {3, 4, 5, 6}},
    {.name = "relu_pilotnet_a1", .op = Op::relu, .in = {2, 24, 31, 98}, .coords = 8},
    {.name = "flatten_pilotnet", .op = Op::flatten, .in = {2, 64, 1, 18}},
    {.name = "dropout_frozen_md1", .op = Op::dropout_frozen, .in = {2, 24, 31, 98}, .coords = 8},
    {.name = "dropout_frozen_small", .op = Op::dropout_frozen, .in = {3, 5, 4, 7}},
    {.name = "dropout_deterministic_md2", .op = Op::dropout_deterministic, .in = {3, 36, 14, 47}, .coords = 8},
    {.name = "dropout_deterministic_small", .op = Op::dropout_deterministic, .in = {2, 3, 5, 5}},
    // The gaze network's layers: its shapes (docs/gaze-network.md), then odd ones.
    {.name = "conv_transpose_dec4", .op = Op::conv_transpose, .in = {3, 128, 4, 8},
     .out = 64, .k = 4, .stride = 2, .coords = 0, .pad = 1},
    {.name = "conv_transpose_dec1", .op = Op::conv_transpose, .in = {2, 32, 32, 64},
     .out = 1, .k = 4, .stride = 2, .coords = 0, .pad = 1},
    {.name = "conv_transpose_dec5_batch9", .op = Op::conv_transpose, .in = {9, 64, 2, 4},
     .out = 64, .k = 4, .stride = 2, .coords = 0, .pad = 1},
    {.name = "conv_transpose_small_k4s2p1", .op = Op::conv_transpose, .in = {3, 3, 5, 6},
     .out = 4, .k = 4, .stride = 2, .pad = 1},
    {.name = "conv_transpose_k3s1p0", .op = Op::conv_transpose, .in = {2, 2, 4, 5}, .out = 3, .k = 3, .stride = 1},
    {.name = "conv_transpose_k3s3p1_gaps", .op = Op::conv_transpose, .in = {5, 2, 3, 4},
     .out = 2, .k = 3, .stride = 3, .pad = 1},
    {.name = "conv_transpose_k5s2p2", .op = Op::conv_transpose, .in = {2, 3, 4, 3},
     .out = 2, .k = 5, .stride = 2, .pad = 2},
    {.name = "conv_transpose_grouped_many", .op = Op::conv_transpose, .in = {37, 2, 2, 3},
     .out = 3, .k = 4, .stride = 2, .coords = 8, .pad = 1},
    // Shapes for the direct kernels (rows of at least 3/4 full vectors): the decoder's dec2 and dec3,
    // a partial vector and a partial channel block (19 = 10 + 9), an odd output width, and a row of
    // five vectors (chunks 4 + 1).
    {.name = "conv_transpose_dec2", .op = Op::conv_transpose, .in = {2, 64, 16, 32},
     .out = 16, .k = 4, .stride = 2, .coords = 0, .pad = 1},
    {.name = "conv_transpose_dec3", .op = Op::conv_transpose, .in = {3, 128, 8, 16},
     .out = 32, .k = 4, .stride = 2, .coords = 0, .pad = 1},
    {.name = "conv_transpose_cout19_partial_vector", .op = Op::conv_transpose, .in = {2, 6, 5, 24},
     .out = 19, .k = 4, .stride = 2, .coords = 4, .pad = 1},
    {.name = "conv_transpose_k5s2p2_odd_width", .op = Op::conv_transpose, .in = {2, 3, 4, 25},
     .out = 5, .k = 5, .stride = 2, .coords = 4, .pad = 2},
    {.name = "conv_transpose_k3s2p0_five_vectors", .op = Op::conv_transpose, .in = {2, 2, 3, 80},
     .out = 3, .k = 3, .stride = 2, .coords = 4},
    {.name = "pad_p1", .op = Op::pad, .in = {2, 3, 5, 7}, .pad = 1},
    {.name = "pad_p2_enc3", .op = Op::pad, .in = {3, 16, 8, 16}, .coords = 8, .pad = 2},
    {.name = "instance_norm_small", .op = Op::instance_norm, .in = {3, 4, 5, 6}},
    {.name = "instance_norm_enc2", .op = Op::instance_norm, .in = {4, 32, 16, 32}, .coords = 8},
    {.name = "instance_norm_dec5_2x4", .op = Op::instance_norm, .in = {5, 8, 2, 4}},
    {.name = "leaky_relu", .op = Op::leaky_relu, .in = {3, 4, 5, 6}},
    {.name = "leaky_relu_enc1", .op = Op::leaky_relu, .in = {2, 16, 32, 64}, .coords = 8},
    {.name = "tanh", .op = Op::tanh, .in = {3, 4, 5, 6}},
    {.name = "sigmoid", .op = Op::sigmoid, .in = {3, 4, 5, 6}},
    {.name = "sigmoid_output", .op = Op::sigmoid, .in = {2, 1, 64, 128}, .coords = 8},
    {.name = "dropout_train_small", .op = Op::dropout_train, .in = {3, 4, 5, 6}},
    {.name = "dropout_train_dec5", .op = Op::dropout_train, .in = {4, 64, 4, 8}, .coords = 8},
    {.name = "concat_small", .op = Op::concat, .in = {3, 5, 4, 6}, .out = 2},
    {.name = "concat_dec4_skip", .op = Op::concat, .in = {2, 128, 4, 8}, .out = 64, .coords = 8},
};
// clang-format on

// base_cases, plus each conv and transposed conv case again with the portable direct kernels and with
// im2col + GEMM.
std::vector<LayerCase> all_cases() {
  std::vector<LayerCase> out;
  for (const LayerCase& c : base_cases) {
    out.push_back(c);
    if (c.op != Op::conv && c.op != Op::conv_transpose) continue;
    for (auto [k, suffix] : {std::pair{ConvKernels::portable, "_portable"}, {ConvKernels::gemm, "_gemm"}}) {
      LayerCase v = c;
      v.kernels = k;
      v.name += suffix;
      out.push_back(v);
    }
  }
  return out;
}

class LayerCaseTest : public ::testing::TestWithParam<LayerCase> {};

TEST_P(LayerCaseTest, FastPathMatchesReferenceAndFiniteDifferences) {
  const LayerCase& c = GetParam();
  ThreadPool pool(2);
  auto inst = make(c, 17);
  Layer& layer = *inst->layer;
  const Shape os = inst->out_shape;

  // 1. forward
  std::vector<float> y(os.size());
  layer.forward({inst->x.data(), c.in}, {y.data(), os}, pool);
  const auto p = gd::nn::test::to_double(inst->arena.values().data(), inst->arena.values().size());
  const auto x = gd::nn::test::to_double(inst->x);
  const auto y_ref = reference_forward(c, *inst, p, x);
  EXPECT_LT(nmse(y.data(), y_ref.data(), y.size()), c.max_nmse) << c.name << " forward";

  // 2. backward with dy = r
  const auto r = random_vector(os.size(), 99);
  std::vector<float> dx(c.in.size());
  inst->arena.zero_grad();
  layer.backward({inst->x.data(), c.in}, {y.data(), os}, {r.data(), os}, {dx.data(), c.in}, pool);
  std::vector<double> dx_ref, dp_ref;
  reference_backward(c, *inst, p, x, gd::nn::test::to_double(r), dx_ref, dp_ref);
  EXPECT_LT(nmse(dx.data(), dx_ref.data(), dx.size()), c.max_nmse) << c.name << " dx";
  const auto grads = inst->arena.grads();
  if (!grads.empty()) {
    EXPECT_LT(nmse(grads.data(), dp_ref.data(), grads.size()), c.max_nmse) << c.name << " dparams";
  }

  // 3. central differences of L = sum(r * y) with the double reference forward.
  const auto rd = gd::nn::test::to_double(r);
  auto loss = [&](const std::vector<double>& pp, const std::vector<double>& xx) {
    return dot(rd, reference_forward(c, *inst, pp, xx));
  };
  const double eps = 1e-6;
  auto expect_close = [&](double analytic, double numeric, double scale, const std::string& what) {
    EXPECT_NEAR(analytic, numeric, 1e-4 * scale + 1e-3 * std::abs(numeric)) << c.name << " " << what;
  };
  std::mt19937 rng(5);
  // (a) along a random direction, for the input and for each parameter tensor
  {
    auto d = random_vector(x.size(), 1234);
    auto dd = gd::nn::test::to_double(d);
    std::vector<double> xp = x, xm = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
      xp[i] += eps * dd[i];
      xm[i] -= eps * dd[i];
    }
    double numeric = (loss(p, xp) - loss(p, xm)) / (2 * eps);
    double analytic = 0, scale = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      analytic += dx[i] * dd[i];
      scale += std::abs(dx[i] * dd[i]);
    }
    expect_close(analytic, numeric, scale, "d/dx along a direction");
  }
  for (std::size_t e = 0; e < inst->arena.entries().size(); ++e) {
    const ParamInfo& info = inst->arena.entries()[e];
    auto d = random_vector(info.count, 4321 + e);
    std::vector<double> pp = p, pm = p;
    double analytic = 0, scale = 0;
    for (std::size_t i = 0; i < info.count; ++i) {
      pp[info.offset + i] += eps * d[i];
      pm[info.offset + i] -= eps * d[i];
      analytic += grads[info.offset + i] * d[i];
      scale += std::abs(grads[info.offset + i] * d[i]);
    }
    expect_close(analytic, (loss(pp, x) - loss(pm, x)) / (2 * eps), scale, info.name + " along a direction");
  }
  // (b) single coordinates
  for (int k = 0; k < c.coords; ++k) {
    std::size_t i = rng() % x.size();
    std::vector<double> xp = x, xm = x;
    xp[i] += eps;
    xm[i] -= eps;
    expect_close(dx[i], (loss(p, xp) - loss(p, xm)) / (2 * eps), std::abs(dx[i]) + 1, "dx[" + std::to_string(i) + "]");
    for (std::size_t e = 0; e < inst->arena.entries().size(); ++e) {
      const ParamInfo& info = inst->arena.entries()[e];
      std::size_t j = info.offset + rng() % info.count;
      std::vector<double> pp = p, pm = p;
      pp[j] += eps;
      pm[j] -= eps;
      expect_close(grads[j], (loss(pp, x) - loss(pm, x)) / (2 * eps), std::abs(grads[j]) + 1,
                   info.name + "[" + std::to_string(j - info.offset) + "]");
    }
  }

  // 4. accumulation: backward adds to whatever the gradient arena holds.
  if (!grads.empty()) {
    std::vector<float> once(grads.begin(), grads.end());
    auto before = random_vector(grads.size(), 77);
    std::copy(before.begin(), before.end(), grads.begin());
    layer.backward({inst->x.data(), c.in}, {y.data(), os}, {r.data(), os}, {dx.data(), c.in}, pool);
    std::vector<float> expect(once.size());
    for (std::size_t i = 0; i < once.size(); ++i) expect[i] = before[i] + once[i];
    EXPECT_LT(nmse(grads.data(), expect.data(), expect.size()), 1e-12) << c.name << " accumulate";
  }

  // 5. one thread gives bit for bit the same result as two (tasks do not depend on the thread count).
  ThreadPool one(1);
  std::vector<float> y1(os.size()), dx1(c.in.size()), dx2(c.in.size());
  layer.forward({inst->x.data(), c.in}, {y1.data(), os}, one);
  EXPECT_EQ(y1, y) << c.name << " forward, 1 vs 2 threads";
  inst->arena.zero_grad();
  layer.backward({inst->x.data(), c.in}, {y.data(), os}, {r.data(), os}, {dx2.data(), c.in}, pool);
  std::vector<float> g2(grads.begin(), grads.end());
  inst->arena.zero_grad();
  layer.backward({inst->x.data(), c.in}, {y1.data(), os}, {r.data(), os}, {dx1.data(), c.in}, one);
  EXPECT_EQ(dx1, dx2) << c.name << " dx, 1 vs 2 threads";
  EXPECT_TRUE(std::equal(g2.begin(), g2.end(), grads.begin())) << c.name << " dparams, 1 vs 2 threads";
}

INSTANTIATE_TEST_SUITE_P(Layers, LayerCaseTest, ::testing::ValuesIn(all_cases()),
                         [](const ::testing::TestParamInfo<LayerCase>& i) { return i.param.name; });

TEST(Layers, DirectKernelsAreAvx512WhenTheBuildTargetsIt) {
#ifdef __AVX512F__
  EXPECT_TRUE(gd::nn::kernels::avx512_compiled());
#else
  EXPECT_FALSE(gd::nn::kernels::avx512_compiled());
#endif
}

// A Conv2D (Cin, Cout, K, stride) whose weights and bias are random_vector(seed).
struct RandomConv {
  ParameterArena arena;
  Conv2D conv;
  RandomConv(int cin, int cout, int k, int stride, std::uint64_t seed) : conv(arena, "c", cin, cout, k, stride) {
    arena.allocate();
    conv.bind(arena);
    auto p = random_vector(arena.values().size(), seed);
    std::copy(p.begin(), p.end(), arena.values().begin());
  }
};

TEST(Layers, FlattenAndReluRunInPlace) {
  ThreadPool pool(2);
  auto x = random_vector(2 * 3 * 4 * 5, 3);
  auto y = x;
  ReLU relu;
  Shape s{2, 3, 4, 5};
  relu.forward({y.data(), s}, {y.data(), s}, pool);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_EQ(y[i], std::max(x[i], 0.0f));
  auto g = random_vector(x.size(), 4), expect = g;
  for (std::size_t i = 0; i < x.size(); ++i) expect[i] = y[i] > 0 ? g[i] : 0;
  relu.backward({y.data(), s}, {y.data(), s}, {g.data(), s}, {g.data(), s}, pool);
  EXPECT_EQ(g, expect);
}

TEST(Layers, ConvWithoutInputGradientStillGivesWeightGradients) {
  ThreadPool pool(2);
  RandomConv random(2, 3, 3, 1, 1);
  Conv2D& conv = random.conv;
  ParameterArena& arena = random.arena;
  Shape in{3, 2, 6, 7}, out = conv.output_shape(in);
  auto x = random_vector(in.size(), 2), dy = random_vector(out.size(), 3);
  std::vector<float> y(out.size()), dx(in.size());
  conv.forward({x.data(), in}, {y.data(), out}, pool);
  conv.backward({x.data(), in}, {y.data(), out}, {dy.data(), out}, {dx.data(), in}, pool);
  std::vector<float> with(arena.grads().begin(), arena.grads().end());
  arena.zero_grad();
  conv.backward({x.data(), in}, {y.data(), out}, {dy.data(), out}, Tensor{}, pool);
  EXPECT_LT(nmse(arena.grads().data(), with.data(), with.size()), 1e-14);
}

// backward_input gives backward()'s input gradient bit for bit and leaves the parameter gradients
// alone, with the direct kernels (stride 1 and 2, one sample and a batch) and the portable ones.
TEST(Layers, ConvInputGradientAloneIsBackwardsAndLeavesTheWeightGradients) {
  ThreadPool pool(2);
  for (ConvKernels k : {ConvKernels::direct, ConvKernels::portable})
    for (int stride : {1, 2})
      for (int n : {1, 5}) {
        RandomConv random(3, 7, 4, stride, 11);
        Conv2D& conv = random.conv;
        conv.set_kernels(k);
        Shape in{n, 3, 12, 21}, out = conv.output_shape(in);
        auto x = random_vector(in.size(), 2), dy = random_vector(out.size(), 3);
        std::vector<float> y(out.size()), dx(in.size()), dx_alone(in.size(), 7.0f);
        conv.forward({x.data(), in}, {y.data(), out}, pool);
        conv.backward({x.data(), in}, {y.data(), out}, {dy.data(), out}, {dx.data(), in}, pool);
        const std::vector<float> grads(random.arena.grads().begin(), random.arena.grads().end());
        conv.backward_input({x.data(), in}, {dy.data(), out}, {dx_alone.data(), in}, pool);
        EXPECT_EQ(0, std::memcmp(dx.data(), dx_alone.data(), sizeof(float) * dx.size()))
            << "stride " << stride << ", batch " << n;
        EXPECT_TRUE(std::equal(grads.begin(), grads.end(), random.arena.grads().begin()));
      }
}

}  // namespace

namespace {

// The fused ReLU stores exactly max(0, conv) with every kernel set, for one sample and for a batch.
TEST(Layers, ConvFusedReluIsMaxOfZeroAndTheConvolution) {
  ThreadPool pool(2);
  for (ConvKernels k : {ConvKernels::direct, ConvKernels::portable, ConvKernels::gemm})
    for (int n : {1, 5}) {
      RandomConv random(3, 20, 5, 2, 11);
      Conv2D& conv = random.conv;
      conv.set_kernels(k);
      Shape in{n, 3, 15, 40}, out = conv.output_shape(in);
      auto x = random_vector(in.size(), 12);
      std::vector<float> plain(out.size()), fused(out.size());
      conv.forward({x.data(), in}, {plain.data(), out}, pool);
      conv.set_fused_relu(true);
      conv.forward({x.data(), in}, {fused.data(), out}, pool);
      int negative = 0;
      for (std::size_t i = 0; i < plain.size(); ++i) {
        EXPECT_EQ(fused[i], std::max(0.0f, plain[i]));
        negative += plain[i] < 0;
      }
      EXPECT_GT(negative, 0);  // the case exercises the clamp
    }
}

// A mask fused into the phase split gives the bits of the convolution of the product formed first,
// for rows that read the inputs out of order and more than once (MC: T passes of one image), on
// stride 2 (the AVX-512 phase split) and stride 1, with the direct and the portable kernels.
TEST(Layers, ConvForwardMaskedIsTheConvolutionOfTheMaskedInput) {
  ThreadPool pool(2);
  for (ConvKernels k : {ConvKernels::direct, ConvKernels::portable})
    for (int stride : {2, 1}) {
      RandomConv random(3, 20, 5, stride, 21);
      Conv2D& conv = random.conv;
      conv.set_kernels(k);
      conv.set_fused_relu(true);
      const Shape in{2, 3, 15, 41};
      const std::vector<int> inputs{1, 0, 1, 1, 0};
      const int rows = static_cast<int>(inputs.size()), hw = in.h * in.w;
      const Shape masks_shape{rows, 1, in.h, in.w}, out = conv.output_shape(in.with_n(rows));
      auto x = random_vector(in.size(), 22, 0.0f, 1.0f);  // a ReLU's output
      auto u = random_vector(masks_shape.size(), 23, 0.0f, 1.0f);
      std::vector<float> m(u.size()), product(in.with_n(rows).size());
      for (std::size_t i = 0; i < u.size(); ++i) m[i] = u[i] < 0.6f ? 1.0f : 0.0f;
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < in.c; ++c)
          for (int q = 0; q < hw; ++q)
            product[(static_cast<std::size_t>(r) * in.c + c) * hw + q] =
                x[(static_cast<std::size_t>(inputs[r]) * in.c + c) * hw + q] * m[static_cast<std::size_t>(r) * hw + q];
      std::vector<float> want(out.size()), got(out.size(), -1.0f);
      conv.forward({product.data(), in.with_n(rows)}, {want.data(), out}, pool);
      conv.forward_masked({x.data(), in}, inputs, {m.data(), masks_shape}, {got.data(), out}, pool);
      int differ = 0;
      for (std::size_t i = 0; i < want.size(); ++i) differ += std::memcmp(&want[i], &got[i], sizeof(float)) != 0;
      EXPECT_EQ(differ, 0) << "stride " << stride << " kernels " << static_cast<int>(k);
      // The masks matter: without them the output differs.
      std::vector<float> unmasked(out.size());
      std::vector<float> ones(m.size(), 1.0f);
      conv.forward_masked({x.data(), in}, inputs, {ones.data(), masks_shape}, {unmasked.data(), out}, pool);
      EXPECT_NE(unmasked, want);
    }
}

// Short output rows run two samples side by side (Conv2D's pair plan): each sample's output has the
// bits of that sample convolved alone (batch 1 takes the single-sample path), for PilotNet's conv3,
// conv4 and conv5 shapes and an odd batch (the last sample has no partner), with and without masks.
TEST(Layers, ConvTwoSamplesSideBySideGiveTheBitsOfEachAlone) {
  ThreadPool pool(2);
  struct Case {
    int cin, cout, k, s, h, w;
  };
  for (const Case c : {Case{36, 48, 5, 2, 14, 47}, Case{48, 64, 3, 1, 5, 22}, Case{64, 64, 3, 1, 3, 20}})
    for (ConvKernels k : {ConvKernels::direct, ConvKernels::portable}) {
      RandomConv random(c.cin, c.cout, c.k, c.s, 31);
      Conv2D& conv = random.conv;
      conv.set_kernels(k);
      conv.set_fused_relu(true);
      const int n = 5;
      const Shape in{n, c.cin, c.h, c.w}, out = conv.output_shape(in), one_out = out.with_n(1);
      auto x = random_vector(in.size(), 32, 0.0f, 1.0f);
      auto u = random_vector(static_cast<std::size_t>(n) * c.h * c.w, 33, 0.0f, 1.0f);
      std::vector<float> m(u.size());
      for (std::size_t i = 0; i < u.size(); ++i) m[i] = u[i] < 0.5f ? 1.0f : 0.0f;
      std::vector<int> rows(n);
      for (int i = 0; i < n; ++i) rows[static_cast<std::size_t>(i)] = i;
      std::vector<float> batch(out.size()), masked(out.size()), alone(one_out.size());
      conv.forward({x.data(), in}, {batch.data(), out}, pool);
      conv.forward_masked({x.data(), in}, rows, {m.data(), Shape{n, 1, c.h, c.w}}, {masked.data(), out}, pool);
      for (int i = 0; i < n; ++i) {
        const std::size_t at = static_cast<std::size_t>(i) * one_out.size();
        conv.forward({x.data() + static_cast<std::size_t>(i) * in.with_n(1).size(), in.with_n(1)},
                     {alone.data(), one_out}, pool);
        EXPECT_EQ(std::memcmp(alone.data(), batch.data() + at, alone.size() * sizeof(float)), 0)
            << "sample " << i << " of conv " << c.cin << "->" << c.cout;
        conv.forward_masked({x.data(), in}, {&i, 1},
                            {m.data() + static_cast<std::size_t>(i) * c.h * c.w, Shape{1, 1, c.h, c.w}},
                            {alone.data(), one_out}, pool);
        EXPECT_EQ(std::memcmp(alone.data(), masked.data() + at, alone.size() * sizeof(float)), 0)
            << "masked sample " << i << " of conv " << c.cin << "->" << c.cout;
      }
    }
}

// The input gradient of two samples side by side (kernels::pad_output_gradient_pair on the pair
// plan) has, in each sample's columns, the bits of that sample's input gradient alone, with the
// AVX-512 and the portable micro-kernels, for PilotNet's conv2..conv5, an even-width stride 2 and a
// stride 3 (the scattered rows).
TEST(Layers, ConvInputGradientOfTwoSamplesSideBySideIsEachAlone) {
  namespace k = gd::nn::kernels;
  struct Case {
    int cin, cout, kernel, s, h, w;
  };
  for (const Case c :
       {Case{36, 48, 5, 2, 14, 47}, Case{48, 64, 3, 1, 5, 22}, Case{64, 64, 3, 1, 3, 20}, Case{5, 9, 4, 2, 9, 30}})
    for (k::Isa isa : {k::Isa::best, k::Isa::portable}) {
      const k::ConvGeometry g{c.cin, c.h, c.w, c.cout, c.kernel, c.s};
      k::ConvGeometry g2 = g;
      g2.in_w = 2 * k::pair_width(c.w, c.s);
      const k::DirectPlan p = k::make_direct_plan(g), p2 = k::make_direct_plan(g2);
      const auto w = random_vector(static_cast<std::size_t>(c.cout) * c.cin * c.kernel * c.kernel, 41);
      std::vector<float> wx(p.wx_floats()), wx2(p2.wx_floats());
      k::pack_dx_weights(p, w.data(), wx.data());
      k::pack_dx_weights(p2, w.data(), wx2.data());
      const std::size_t dy_floats = static_cast<std::size_t>(c.cout) * g.out_h() * g.out_w();
      const std::size_t dx_floats = static_cast<std::size_t>(c.cin) * c.h * c.w;
      const auto dya = random_vector(dy_floats, 42), dyb = random_vector(dy_floats, 43);
      std::vector<float> dyp(p.dyp_floats()), dyp2(p2.dyp_floats()), dx(dx_floats);
      std::vector<float> dxa(dx_floats, 9.0f), dxb(dx_floats, 9.0f);
      std::vector<float> scratch(std::max(p.scratch_floats(), p2.scratch_floats()));
      k::pad_output_gradient_pair(p2, g.out_w(), dya.data(), dyb.data(), dyp2.data());
      k::direct_backward_input_pair(p2, isa, dyp2.data(), wx2.data(), c.w, dxa.data(), dxb.data(), scratch.data());
      for (int side = 0; side < 2; ++side) {
        k::pad_output_gradient(p, side == 0 ? dya.data() : dyb.data(), dyp.data());
        k::direct_backward_input(p, isa, dyp.data(), wx.data(), dx.data(), scratch.data());
        const std::vector<float>& got = side == 0 ? dxa : dxb;
        int differ = 0;
        for (std::size_t i = 0; i < dx_floats; ++i) differ += std::memcmp(&dx[i], &got[i], sizeof(float)) != 0;
        EXPECT_EQ(differ, 0) << "side " << side << " of conv " << c.cin << "->" << c.cout << " isa "
                             << static_cast<int>(isa);
      }
    }
}

// Conv2D's backward pass, which takes input gradients two at a time where that saves vectors (within
// a weight-gradient group, or across groups of one sample: conv2), gives each sample of a batch the
// input gradient of that sample alone (batch 1 runs singly).
TEST(Layers, ConvBackwardOfABatchGivesEachSampleItsOwnInputGradient) {
  ThreadPool pool(2);
  struct Case {
    int cin, cout, k, s, h, w;
  };
  for (const Case c :
       {Case{24, 36, 5, 2, 31, 98}, Case{36, 48, 5, 2, 14, 47}, Case{48, 64, 3, 1, 5, 22}, Case{64, 64, 3, 1, 3, 20}}) {
    RandomConv random(c.cin, c.cout, c.k, c.s, 51);
    Conv2D& conv = random.conv;
    const int n = 5;
    const Shape in{n, c.cin, c.h, c.w}, out = conv.output_shape(in), one = in.with_n(1), one_out = out.with_n(1);
    auto x = random_vector(in.size(), 52), dy = random_vector(out.size(), 53);
    std::vector<float> y(out.size()), dx(in.size()), dx1(one.size());
    conv.forward({x.data(), in}, {y.data(), out}, pool);
    conv.backward({x.data(), in}, {y.data(), out}, {dy.data(), out}, {dx.data(), in}, pool);
    for (int i = 0; i < n; ++i) {
      conv.backward({x.data() + i * one.size(), one}, {y.data() + i * one_out.size(), one_out},
                    {dy.data() + i * one_out.size(), one_out}, {dx1.data(), one}, pool);
      EXPECT_EQ(std::memcmp(dx1.data(), dx.data() + i * one.size(), sizeof(float) * one.size()), 0)
          << "sample " << i << " of conv " << c.cin << "->" << c.cout;
    }
  }
}

}  // namespace

TEST(Layers, SigmoidIsWithinFourUlpOfTheDoubleSigmoidEverywhereAndKeepsNan) {
  // Every float exponent from 2^-30 to 2^7 with both signs, the edges of exp's range, and the
  // specials; 1001 values, so that the last block of 16 is partial.
  std::vector<float> x = {0.0f,
                          -0.0f,
                          87.3f,
                          -87.3f,
                          87.5f,
                          -87.5f,
                          88.0f,
                          -88.0f,
                          100.0f,
                          -100.0f,
                          std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  std::mt19937 rng(3);
  while (x.size() < 1000) {
    const float m = std::uniform_real_distribution<float>(1.0f, 2.0f)(rng);
    const int e = std::uniform_int_distribution<int>(-30, 6)(rng);
    x.push_back((x.size() % 2 ? -1.0f : 1.0f) * std::ldexp(m, e));
  }
  x.push_back(std::numeric_limits<float>::quiet_NaN());
  const Shape s{1, 1, 1, static_cast<int>(x.size())};
  std::vector<float> y(x.size());
  ThreadPool pool(1);
  Sigmoid().forward({x.data(), s}, {y.data(), s}, pool);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const double ref = 1.0 / (1.0 + std::exp(-static_cast<double>(x[i])));
    const float rf = static_cast<float>(ref);
    const double ulp = std::nextafter(rf, 2.0f) - rf;
    // Below exp's normal range the sigmoid is 0 (the true value is under 2e-38).
    if (ref < 2e-38)
      EXPECT_LT(y[i], 2e-38f) << "x = " << x[i];
    else
      EXPECT_LE(std::abs(y[i] - ref), 4 * ulp) << "x = " << x[i];
  }
  EXPECT_TRUE(std::isnan(y.back()));
}
