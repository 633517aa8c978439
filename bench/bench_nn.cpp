// PilotNet-gray speed (docs/nn-speed.md): inference img/s at batch 1, 32 and 256, MC dropout (T = 50) ms per
// image for 1 and 16 images, and training samples/s at batch 64 (keep maps from gaze maps, train-mode
// forward, MSE, backward, Adam), on 1 and 2 threads (the benchmark argument); each with the GFLOP/s
// reached ("GFLOP/s", the FLOP counts of docs/nn-speed.md) and its fraction of the measured fp32 peak ("peak": 216
// GFLOP/s per core). The same workloads as ../shared/bench/torch-anchor: bench/compare_torch.sh runs
// both in one session and prints the ratios (docs/nn-speed.md: the machine is noisy, compare ratios only).
// BM_infer_gemm is the engine before the direct kernels (im2col + Eigen GEMM), BM_conv the per-layer kernels.
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <random>

#include "bench/bench_support.hpp"
#include "core/nn/adam.hpp"
#include "core/nn/loss.hpp"
#include "core/nn/pilotnet.hpp"

using namespace gd::nn;
using gd::bench::counters;
using gd::bench::Interference;
using gd::bench::uniform;

namespace {

constexpr double forward_flop = 46.46e6, train_flop = 135.7e6;  // per image / sample (docs/nn-speed.md)

// One Gaussian blob per image at 66x200, as the torch anchor's gaze maps.
std::vector<cv::Mat> gaze_maps(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<cv::Mat> maps;
  for (int i = 0; i < n; ++i) {
    cv::Mat m(66, 200, CV_32F);
    const double cy = u(rng) * 66, cx = u(rng) * 200, s = 10 + 20 * u(rng);
    for (int y = 0; y < 66; ++y)
      for (int x = 0; x < 200; ++x)
        m.at<float>(y, x) = static_cast<float>(std::exp(-((y - cy) * (y - cy) + (x - cx) * (x - cx)) / (2 * s * s)));
    maps.push_back(m);
  }
  return maps;
}

struct Batch {
  int n;
  std::vector<float> images, keep1, keep2;
  Batch(int n_, std::uint64_t seed) : n(n_) {
    images = uniform(PilotNet::input_shape.with_n(n).size(), seed, -0.5f, 0.5f);
    keep1.resize(PilotNet::keep1_shape.with_n(n).size());
    keep2.resize(PilotNet::keep2_shape.with_n(n).size());
    auto maps = gaze_maps(n, seed + 1);
    for (int i = 0; i < n; ++i)
      pilotnet_keep_maps(maps[static_cast<std::size_t>(i)], 0.5f, &keep1[i * 31 * 98], &keep2[i * 14 * 47]);
  }
  PilotNetBatch view() const {
    return {{images.data(), PilotNet::input_shape.with_n(n)},
            {keep1.data(), PilotNet::keep1_shape.with_n(n)},
            {keep2.data(), PilotNet::keep2_shape.with_n(n)}};
  }
};

void use_kernels(PilotNet& net, ConvKernels k) {
  for (int i = 0; i < 5; ++i) net.conv(i).set_kernels(k);
}

void infer(benchmark::State& state, ConvKernels kernels) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int batch = static_cast<int>(state.range(1));
  PilotNet net(pool, 1);
  use_kernels(net, kernels);
  Batch b(batch, 7);
  net.reserve(batch);
  net.predict(b.view());
  Interference interference;
  for (auto _ : state) benchmark::DoNotOptimize(net.predict(b.view()).data[0]);
  counters(state, batch, batch * forward_flop, interference);
  state.counters["ms/batch"] = benchmark::Counter(static_cast<double>(state.iterations()) / 1e3,
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_infer(benchmark::State& state) { infer(state, ConvKernels::direct); }
void BM_infer_gemm(benchmark::State& state) { infer(state, ConvKernels::gemm); }
BENCHMARK(BM_infer)->ArgNames({"threads", "batch"})->ArgsProduct({{1, 2}, {1, 32, 256}})->UseRealTime();
BENCHMARK(BM_infer_gemm)->ArgNames({"threads", "batch"})->ArgsProduct({{1, 2}, {32}})->UseRealTime();

void BM_mc_T50(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int images = static_cast<int>(state.range(1));
  PilotNet net(pool, 1);
  Batch b(images, 9);
  McOptions o;
  o.passes = 50;
  o.seed = 3;
  std::vector<float> samples(static_cast<std::size_t>(images) * 50), mean(static_cast<std::size_t>(images)),
      var(static_cast<std::size_t>(images));
  net.mc_forward(b.view(), o, samples);
  Interference interference;
  for (auto _ : state) {
    net.mc_forward(b.view(), o, samples);
    mc_statistics(samples, 50, mean, var);
    benchmark::DoNotOptimize(mean.data());
  }
  counters(state, images, images * 50 * forward_flop, interference);
  state.counters["ms/img"] = benchmark::Counter(images * static_cast<double>(state.iterations()) / 1e3,
                                                benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_mc_T50)->ArgNames({"threads", "images"})->ArgsProduct({{1, 2}, {1, 16}})->UseRealTime();

void BM_train(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int batch = static_cast<int>(state.range(1));
  PilotNet net(pool, 1);
  Adam adam(net.parameters(), {1e-4f});
  // Four batches in rotation, keep maps rebuilt from the gaze maps every step (as the torch anchor
  // interpolates its gaze maps inside forward).
  std::vector<Batch> batches;
  std::vector<std::vector<cv::Mat>> maps;
  std::vector<std::vector<float>> targets;
  for (int i = 0; i < 4; ++i) {
    batches.emplace_back(batch, 10 + static_cast<std::uint64_t>(i));
    maps.push_back(gaze_maps(batch, 20 + static_cast<std::uint64_t>(i)));
    targets.push_back(uniform(static_cast<std::size_t>(batch), 30 + static_cast<std::uint64_t>(i), -1, 1));
  }
  std::vector<float> dy(static_cast<std::size_t>(batch));
  net.reserve(batch);
  std::uint32_t step = 0;
  Interference interference;
  for (auto _ : state) {
    const int k = static_cast<int>(step % 4);
    Batch& b = batches[static_cast<std::size_t>(k)];
    for (int i = 0; i < batch; ++i)
      pilotnet_keep_maps(maps[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)], 0.5f, &b.keep1[i * 31 * 98],
                         &b.keep2[i * 14 * 47]);
    net.parameters().zero_grad();
    ConstTensor y = net.forward(b.view(), {DropoutMode::train, 1, step});
    LossValue l = mse_loss(y, targets[static_cast<std::size_t>(k)].data(), {dy.data(), {batch, 1, 1, 1}});
    net.backward({dy.data(), {batch, 1, 1, 1}});
    adam.step(net.parameters());
    benchmark::DoNotOptimize(l.mse);
    ++step;
  }
  counters(state, batch, batch * train_flop, interference);
}
BENCHMARK(BM_train)->ArgNames({"threads", "batch"})->Args({1, 64})->Args({2, 64})->UseRealTime();

// Per-layer kernels (where the direct kernels start): conv i (0..4 = conv1..conv5) forward, or backward with
// weight and input gradients (conv1: weight gradients only, as in training), batch 64.
// kernels: 0 direct (AVX-512 when built for it), 1 portable direct, 2 im2col + GEMM.
void BM_conv(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int layer = static_cast<int>(state.range(1));
  const bool backward = state.range(2) != 0;
  const int batch = 64;
  PilotNet net(pool, 1);
  Conv2D& conv = net.conv(layer);
  conv.set_kernels(static_cast<ConvKernels>(state.range(3)));
  static const Shape inputs[5] = {{1, 1, 66, 200}, {1, 24, 31, 98}, {1, 36, 14, 47}, {1, 48, 5, 22}, {1, 64, 3, 20}};
  const Shape in = inputs[layer].with_n(batch), out = conv.output_shape(in);
  auto x = uniform(in.size(), 1, -1, 1), dy = uniform(out.size(), 2, -1, 1);
  std::vector<float> y(out.size()), dx(in.size());
  conv.forward({x.data(), in}, {y.data(), out}, pool);
  Interference interference;
  for (auto _ : state) {
    if (backward)
      conv.backward({x.data(), in}, {y.data(), out}, {dy.data(), out}, layer == 0 ? Tensor{} : Tensor{dx.data(), in},
                    pool);
    else
      conv.forward({x.data(), in}, {y.data(), out}, pool);
  }
  const double macs = static_cast<double>(out.size()) * conv.in_channels() * conv.kernel() * conv.kernel();
  counters(state, batch, 2 * macs * (backward ? (layer == 0 ? 1 : 2) : 1), interference);
}
BENCHMARK(BM_conv)
    ->ArgNames({"threads", "conv", "backward", "kernels"})
    ->ArgsProduct({{1, 2}, {0, 1, 2, 3, 4}, {0, 1}, {0, 2}})
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
