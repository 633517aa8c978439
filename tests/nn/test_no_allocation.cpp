// After a warm-up call, the hot paths allocate nothing through operator new (activations, workspaces,
// masks and row tables are grow-only buffers). Eigen's GEMM packing buffers use malloc directly and
// are outside this count (docs/nn-speed.md), and so is building keep maps (cv::resize allocates its small
// coefficient tables per call); this test guards our own code.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "core/nn/adam.hpp"
#include "core/nn/loss.hpp"
#include "core/nn/pilotnet.hpp"

namespace {
std::atomic<long> news{0};
}

void* operator new(std::size_t n) {
  news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace gd::nn;

TEST(NoAllocation, TrainingStepAndMcForwardAfterWarmUp) {
  ThreadPool pool(2);
  PilotNet net(pool, 1);
  Adam adam(net.parameters());
  const int n = 8;
  std::vector<float> images(PilotNet::input_shape.with_n(n).size(), 0.1f), k1(PilotNet::keep1_shape.with_n(n).size()),
      k2(PilotNet::keep2_shape.with_n(n).size()), targets(n, 1.0f), dy(n), samples(2 * 10);
  cv::Mat gaze(66, 200, CV_32F, cv::Scalar(0));
  gaze.at<float>(30, 100) = 1;
  PilotNetBatch b{{images.data(), PilotNet::input_shape.with_n(n)},
                  {k1.data(), PilotNet::keep1_shape.with_n(n)},
                  {k2.data(), PilotNet::keep2_shape.with_n(n)}};
  PilotNetBatch two{b.images.first(2), b.keep1.first(2), b.keep2.first(2)};
  McOptions mc;
  mc.passes = 10;
  for (int i = 0; i < n; ++i) pilotnet_keep_maps(gaze, 0.7f, k1.data() + i * 31 * 98, k2.data() + i * 14 * 47);
  auto step = [&](std::uint32_t s) {
    net.parameters().zero_grad();
    ConstTensor y = net.forward(b, {DropoutMode::train, 1, s});
    mse_loss(y, targets.data(), {dy.data(), {n, 1, 1, 1}});
    net.backward({dy.data(), {n, 1, 1, 1}});
    adam.step(net.parameters());
    net.predict(b);
    net.mc_forward(two, mc, samples);
  };
  step(0);  // warm-up: buffers grow to their size here
  const long before = news.load();
  step(1);
  step(2);
  EXPECT_EQ(news.load() - before, 0) << "operator new calls on the hot path";
}
