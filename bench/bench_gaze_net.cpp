// The gaze network's speed (docs/nn-speed.md, "The gaze network"): the generator's inference img/s at
// batch 1 and 16 (what `gazedrop gaze estimate` runs), and the Pix2Pix training step's samples/s at
// batch 16 (what `gazedrop gaze train` runs: the generator forward, the discriminator on the real and
// the generated pairs and its Adam step, then the generator's L1 + cGAN gradient through the updated
// discriminator and its Adam step), on 1 and 2 threads, the default 128 x 64 network. The same
// workloads as bench/torch_gaze.py: bench/compare_torch.sh --gaze runs both in one session.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>

#include "bench/bench_support.hpp"
#include "core/nn/adam.hpp"
#include "core/nn/gaze_loss.hpp"
#include "core/nn/gaze_net.hpp"

using namespace gd::nn;
using gd::bench::counters;
using gd::bench::Interference;
using gd::bench::uniform;

namespace {

// Multiply-adds x 2 of the generator's convolutions per image (instance norm, activations left out).
double generator_flop(const GazeNetConfig& c) {
  double f = 0;
  const auto& w = c.widths;
  for (int i = 1; i <= 5; ++i) {  // enc_i: 4x4 stride 2 down to H/2^i
    const int cin = i == 1 ? 1 : w[static_cast<std::size_t>(i - 2)], cout = w[static_cast<std::size_t>(i - 1)];
    f += 2.0 * cout * cin * 16 * (c.height >> i) * (c.width >> i);
  }
  for (int i = 5; i >= 1; --i) {  // dec_i: from H/2^i up to H/2^(i-1)
    const int cin = i == 5 ? w[4] : 2 * w[static_cast<std::size_t>(i - 1)];
    const int cout = i == 1 ? 1 : w[static_cast<std::size_t>(i - 2)];
    f += 2.0 * cout * cin * 16 * (c.height >> i) * (c.width >> i);
  }
  return f;
}

// Targets in [0,1] as the trainer makes them: one blob per image, scaled to its maximum.
std::vector<float> blob_targets(int n, const GazeNetConfig& c, std::uint64_t seed) {
  std::vector<float> t(static_cast<std::size_t>(n) * c.width * c.height);
  const std::vector<float> centre = uniform(static_cast<std::size_t>(2 * n), seed, 0.2f, 0.8f);
  const double s = 0.05 * c.width;
  for (int i = 0; i < n; ++i)
    for (int y = 0; y < c.height; ++y)
      for (int x = 0; x < c.width; ++x) {
        const double dx = x - centre[2 * i] * c.width, dy = y - centre[2 * i + 1] * c.height;
        t[(static_cast<std::size_t>(i) * c.height + y) * c.width + x] =
            static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * s * s)));
      }
  return t;
}

void BM_gaze_infer(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int batch = static_cast<int>(state.range(1));
  GazeNetConfig c;
  GazeGenerator g(pool, c, 1);
  std::vector<float> x = uniform(g.input_shape(batch).size(), 7, -1, 1);
  g.reserve(batch);
  g.predict({x.data(), g.input_shape(batch)});
  Interference interference;
  for (auto _ : state) benchmark::DoNotOptimize(g.predict({x.data(), g.input_shape(batch)}).data[0]);
  counters(state, batch, batch * generator_flop(c), interference);
}
BENCHMARK(BM_gaze_infer)->ArgNames({"threads", "batch"})->ArgsProduct({{1, 2}, {1, 16}})->UseRealTime();

void BM_gaze_train(benchmark::State& state) {
  ThreadPool pool(static_cast<int>(state.range(0)));
  const int n = static_cast<int>(state.range(1));
  GazeNetConfig c;
  GazeGenerator g(pool, c, 1);
  PatchDiscriminator d(pool, c, 2);
  Adam opt_g(g.parameters(), {2e-4f, 0.5f}), opt_d(d.parameters(), {2e-4f, 0.5f});
  g.reserve(n);
  const Shape shape = g.input_shape(n), dshape = d.output_shape(n);
  std::vector<float> x = uniform(shape.size(), 7, -1, 1), t = blob_targets(n, c, 8);
  std::vector<float> fake(shape.size()), dmap(shape.size()), dgan(shape.size()), dz(dshape.size());
  std::uint32_t step = 0;
  Interference interference;
  for (auto _ : state) {
    ConstTensor y = g.forward({x.data(), shape}, {DropoutMode::train, 1, step++});
    std::memcpy(fake.data(), y.data, sizeof(float) * y.size());
    d.parameters().zero_grad();
    bce_with_logits_loss(d.forward({x.data(), shape}, {t.data(), shape}), 1.0f, {dz.data(), dshape}, 0.5f);
    d.backward({dz.data(), dshape}, {});
    bce_with_logits_loss(d.forward({x.data(), shape}, {fake.data(), shape}), 0.0f, {dz.data(), dshape}, 0.5f);
    d.backward({dz.data(), dshape}, {});
    opt_d.step(d.parameters());
    g.parameters().zero_grad();
    l1_loss({fake.data(), shape}, t.data(), {dmap.data(), shape}, 100.0f);
    bce_with_logits_loss(d.forward({x.data(), shape}, {fake.data(), shape}), 1.0f, {dz.data(), dshape});
    d.backward_maps_only({dz.data(), dshape}, {dgan.data(), shape});
    for (std::size_t k = 0; k < dmap.size(); ++k) dmap[k] += dgan[k];
    g.backward({dmap.data(), shape});
    opt_g.step(g.parameters());
    benchmark::DoNotOptimize(g.parameters().values().data());
  }
  // The generator's forward and backward (~3 forwards) and the discriminator's share are not
  // counted apart: GFLOP/s here is of 3 generator forwards per sample, a lower bound.
  counters(state, n, 3 * n * generator_flop(c), interference);
}
BENCHMARK(BM_gaze_train)->ArgNames({"threads", "batch"})->ArgsProduct({{1, 2}, {16}})->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
