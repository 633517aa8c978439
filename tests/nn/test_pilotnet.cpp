// PilotNet-gray: its parameters (251,019, torch's names and layouts), its seeded initialisation, the
// fast forward against a double-precision reference network, analytic gradients of the whole network
// against central differences with the dropout masks frozen, thread-count and batch invariance, and the
// MC-dropout API against plain forwards with the same masks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/nn/pilotnet.hpp"
#include "tests/nn/nn_test_support.hpp"

using namespace gd::nn;
using gd::nn::test::nmse;
using gd::nn::test::random_gaze_map;
using gd::nn::test::random_vector;

namespace {

// A batch: images in [-0.5, 0.5] (the default normalisation), keep maps from random gaze maps.
struct Batch {
  int n;
  std::vector<float> images, keep1, keep2;
  Batch(int n_, std::uint64_t seed, float dp = 0.7f) : n(n_) {
    images = random_vector(PilotNet::input_shape.with_n(n).size(), seed, -0.5f, 0.5f);
    keep1.resize(PilotNet::keep1_shape.with_n(n).size());
    keep2.resize(PilotNet::keep2_shape.with_n(n).size());
    for (int i = 0; i < n; ++i)
      pilotnet_keep_maps(random_gaze_map(66, 200, seed * 31 + static_cast<std::uint64_t>(i)), dp,
                         keep1.data() + i * 31 * 98, keep2.data() + i * 14 * 47);
  }
  PilotNetBatch view() const {
    return {{images.data(), PilotNet::input_shape.with_n(n)},
            {keep1.data(), PilotNet::keep1_shape.with_n(n)},
            {keep2.data(), PilotNet::keep2_shape.with_n(n)}};
  }
};

TEST(PilotNet, HasTheDesignedParameters) {
  ThreadPool pool(1);
  PilotNet net(pool);
  EXPECT_EQ(net.parameters().parameter_count(), 251019u);
  const std::vector<std::pair<std::string, std::vector<int>>> expect = {
      {"conv1.weight", {24, 1, 5, 5}},  {"conv1.bias", {24}}, {"conv2.weight", {36, 24, 5, 5}}, {"conv2.bias", {36}},
      {"conv3.weight", {48, 36, 5, 5}}, {"conv3.bias", {48}}, {"conv4.weight", {64, 48, 3, 3}}, {"conv4.bias", {64}},
      {"conv5.weight", {64, 64, 3, 3}}, {"conv5.bias", {64}}, {"fc1.weight", {100, 1152}},      {"fc1.bias", {100}},
      {"fc2.weight", {50, 100}},        {"fc2.bias", {50}},   {"fc3.weight", {10, 50}},         {"fc3.bias", {10}},
      {"fc4.weight", {1, 10}},          {"fc4.bias", {1}}};
  ASSERT_EQ(net.parameters().entries().size(), expect.size());
  for (std::size_t i = 0; i < expect.size(); ++i) {
    EXPECT_EQ(net.parameters().entries()[i].name, expect[i].first);
    EXPECT_EQ(net.parameters().entries()[i].dims, expect[i].second);
    EXPECT_EQ(net.parameters().entries()[i].offset % 16, 0u);
  }
}

TEST(PilotNet, InitialisationIsTorchDefaultAndSeeded) {
  ThreadPool pool(1);
  PilotNet a(pool, 7), b(pool, 7), c(pool, 8);
  EXPECT_TRUE(
      std::equal(a.parameters().values().begin(), a.parameters().values().end(), b.parameters().values().begin()));
  EXPECT_FALSE(
      std::equal(a.parameters().values().begin(), a.parameters().values().end(), c.parameters().values().begin()));
  for (std::size_t e = 0; e < a.parameters().entries().size(); ++e) {
    const ParamInfo& p = a.parameters().entries()[e];
    const float* v = a.parameters().value({static_cast<int>(e)});
    const double bound = 1.0 / std::sqrt(p.fan_in);
    double sum = 0, sq = 0;
    for (std::size_t i = 0; i < p.count; ++i) {
      ASSERT_LE(std::abs(v[i]), bound) << p.name;
      sum += v[i];
      sq += static_cast<double>(v[i]) * v[i];
    }
    if (p.count >= 1000) {  // U(-b, b): mean 0, variance b^2/3
      const double n = static_cast<double>(p.count), var = bound * bound / 3;
      EXPECT_NEAR(sum / n, 0, 5 * std::sqrt(var / n)) << p.name;
      EXPECT_NEAR(sq / n, var, 5 * var * std::sqrt(0.8 / n)) << p.name;
    }
  }
}

// The masks of MD1/MD2 from the last forward as doubles (for the reference network).
std::vector<double> mask_of(const ModulatedDropout& md) {
  return gd::nn::test::to_double(md.multiplier().data, md.multiplier().size());
}

TEST(PilotNet, ForwardMatchesDoubleReference) {
  ThreadPool pool(2);
  PilotNet net(pool, 3);
  Batch b(3, 5);
  for (DropoutMode mode : {DropoutMode::deterministic, DropoutMode::train}) {
    ConstTensor y = net.forward(b.view(), {mode, 99, 4});
    std::vector<float> got(y.data, y.data + y.size());
    gd::nn::test::ReferencePilotNet ref(net, gd::nn::test::to_double(b.images), b.n, mask_of(net.md1()),
                                        mask_of(net.md2()));
    const auto& want = ref.forward();
    EXPECT_LT(nmse(got.data(), want.data(), got.size()), 1e-10)
        << (mode == DropoutMode::train ? "train" : "deterministic");
  }
}

TEST(PilotNet, WholeNetworkGradientsMatchCentralDifferencesWithFrozenMasks) {
  ThreadPool pool(2);
  PilotNet net(pool, 11);
  Batch b(2, 6);
  // Train-mode forward draws the masks; the reference network then uses exactly those masks.
  ConstTensor y = net.forward(b.view(), {DropoutMode::train, 2019, 1});
  const int n = b.n;
  const auto r = random_vector(static_cast<std::size_t>(n), 123);  // L = sum(r * y)
  net.parameters().zero_grad();
  net.backward({r.data(), {n, 1, 1, 1}});
  gd::nn::test::ReferencePilotNet ref(net, gd::nn::test::to_double(b.images), n, mask_of(net.md1()),
                                      mask_of(net.md2()));
  ref.cache_base();
  {
    std::vector<float> yf(y.data, y.data + n);
    EXPECT_LT(nmse(yf.data(), ref.forward().data(), yf.size()), 1e-10);
  }
  auto loss = [&](int stage) {
    const auto& out = ref.forward(stage);
    double l = 0;
    for (int i = 0; i < n; ++i) l += r[static_cast<std::size_t>(i)] * out[static_cast<std::size_t>(i)];
    return l;
  };
  const std::uint64_t base_pattern = (ref.forward(0), ref.relu_pattern());
  const ParameterArena& a = net.parameters();
  int checked = 0, skipped = 0;
  std::mt19937 rng(3);
  for (std::size_t e = 0; e < a.entries().size(); ++e) {
    const ParamInfo& info = a.entries()[e];
    const int stage = static_cast<int>(e / 2);
    const float* g = a.grad({static_cast<int>(e)});
    auto& p = ref.params()[e];
    const std::vector<double> saved = p;
    // Along a random direction over the whole tensor, then two single coordinates.
    std::vector<std::vector<double>> directions;
    auto d = random_vector(info.count, 1000 + e);
    directions.emplace_back(d.begin(), d.end());
    for (int k = 0; k < 2; ++k) {
      std::vector<double> unit(info.count, 0.0);
      unit[rng() % info.count] = 1.0;
      directions.push_back(std::move(unit));
    }
    for (const auto& dir : directions) {
      double analytic = 0, scale = 0;
      for (std::size_t i = 0; i < info.count; ++i) {
        analytic += g[i] * dir[i];
        scale += std::abs(g[i] * dir[i]);
      }
      bool done = false;
      for (double eps : {1e-6, 1e-7}) {
        for (std::size_t i = 0; i < info.count; ++i) p[i] = saved[i] + eps * dir[i];
        const double lp = loss(stage);
        const bool kink_p = ref.relu_pattern() != base_pattern;
        for (std::size_t i = 0; i < info.count; ++i) p[i] = saved[i] - eps * dir[i];
        const double lm = loss(stage);
        const bool kink_m = ref.relu_pattern() != base_pattern;
        p = saved;
        if (kink_p || kink_m) continue;  // a ReLU input crossed 0: the difference is not a derivative
        const double numeric = (lp - lm) / (2 * eps);
        EXPECT_NEAR(analytic, numeric, 2e-4 * scale + 1e-3 * std::abs(numeric) + 1e-7) << info.name;
        done = true;
        break;
      }
      (done ? checked : skipped)++;
    }
  }
  std::printf("whole-network gradient checks: %d checked, %d skipped at ReLU kinks\n", checked, skipped);
  EXPECT_GE(checked, 50);
}

TEST(PilotNet, BackwardAccumulatesAndFrozenRepeatsTrainMasks) {
  ThreadPool pool(2);
  PilotNet net(pool, 1);
  Batch b(4, 2);
  ConstTensor y = net.forward(b.view(), {DropoutMode::train, 5, 0});
  std::vector<float> y_train(y.data, y.data + y.size());
  std::vector<float> dy = {0.5f, -1.0f, 0.25f, 2.0f};
  net.parameters().zero_grad();
  net.backward({dy.data(), {4, 1, 1, 1}});
  std::vector<float> once(net.parameters().grads().begin(), net.parameters().grads().end());
  // Frozen mode repeats the train masks exactly; a second backward adds the same gradients again.
  y = net.forward(b.view(), {DropoutMode::frozen});
  EXPECT_EQ(std::vector<float>(y.data, y.data + y.size()), y_train);
  net.backward({dy.data(), {4, 1, 1, 1}});
  std::vector<float> twice(once.size());
  for (std::size_t i = 0; i < once.size(); ++i) twice[i] = 2 * once[i];
  EXPECT_LT(nmse(net.parameters().grads().data(), twice.data(), twice.size()), 1e-12);
  double norm = 0;
  for (float g : once) norm += g * g;
  EXPECT_GT(norm, 0);
  net.parameters().zero_grad();
  for (float g : net.parameters().grads()) ASSERT_EQ(g, 0.0f);
}

TEST(PilotNet, ResultsAreBitForBitTheSameForOneOrTwoThreadsAndAnyBatch) {
  ThreadPool one(1), two(2);
  PilotNet net(two, 4);
  Batch b(5, 9);
  ConstTensor y2 = net.forward(b.view(), {DropoutMode::train, 3, 2});
  std::vector<float> a(y2.data, y2.data + 5);
  std::vector<float> m1(net.md1().multiplier().data, net.md1().multiplier().data + net.md1().multiplier().size());
  std::vector<float> dy = {1, 2, 3, 4, 5};
  net.parameters().zero_grad();
  net.backward({dy.data(), {5, 1, 1, 1}});
  std::vector<float> g2(net.parameters().grads().begin(), net.parameters().grads().end());

  net.set_pool(one);
  ConstTensor y1 = net.forward(b.view(), {DropoutMode::train, 3, 2});
  // Bit for bit: masks, outputs and gradients.
  EXPECT_TRUE(std::equal(a.begin(), a.end(), y1.data));
  EXPECT_TRUE(std::equal(m1.begin(), m1.end(), net.md1().multiplier().data));
  net.parameters().zero_grad();
  net.backward({dy.data(), {5, 1, 1, 1}});
  EXPECT_TRUE(std::equal(g2.begin(), g2.end(), net.parameters().grads().begin()));

  // Each sample alone gives the same output as in the batch (deterministic mode).
  net.set_pool(two);
  ConstTensor yb = net.predict(b.view());
  std::vector<float> batch_out(yb.data, yb.data + 5);
  for (int i = 0; i < 5; ++i) {
    PilotNetBatch one_view{{b.images.data() + i * 13200, PilotNet::input_shape},
                           {b.keep1.data() + i * 31 * 98, PilotNet::keep1_shape},
                           {b.keep2.data() + i * 14 * 47, PilotNet::keep2_shape}};
    EXPECT_NEAR(net.predict(one_view).data[0], batch_out[static_cast<std::size_t>(i)],
                1e-5 * (1 + std::abs(batch_out[static_cast<std::size_t>(i)])));
  }
}

TEST(PilotNet, McForwardEqualsPlainForwardsWithTheSameMasks) {
  ThreadPool pool(2);
  PilotNet net(pool, 21);
  Batch b(3, 4);
  const int T = 6;
  const std::uint32_t ids[3] = {100, 7, 52};
  McOptions o;
  o.passes = T;
  o.seed = 77;
  o.sample_ids = ids;
  std::vector<float> s64(3 * T), s7(3 * T);
  o.rows_per_batch = 64;
  net.mc_forward(b.view(), o, s64);
  o.rows_per_batch = 7;  // chunks that split images across batches
  net.mc_forward(b.view(), o, s7);
  EXPECT_LT(nmse(s7.data(), s64.data(), s64.size()), 1e-12);
  for (int t = 0; t < T; ++t) {
    ConstTensor y = net.forward(b.view(), {DropoutMode::mc, 77, static_cast<std::uint32_t>(t), ids});
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(s64[static_cast<std::size_t>(i * T + t)], y.data[i], 1e-5 * (1 + std::abs(y.data[i])))
          << i << " " << t;
  }
  // Different passes draw different masks: the samples of one image are not all equal.
  EXPECT_NE(s64[0], s64[1]);
  std::vector<float> mean(3), var(3);
  mc_statistics(s64, T, mean, var);
  for (int i = 0; i < 3; ++i) EXPECT_GT(var[static_cast<std::size_t>(i)], 0.0f);
}

TEST(PilotNet, McWithKeepOneIsDeterministicWithZeroVariance) {
  ThreadPool pool(2);
  PilotNet net(pool, 2);
  Batch b(2, 8, 0.0f);  // dp = 0: K = 1, nothing is ever dropped
  std::vector<float> s(2 * 50), mean(2), var(2);
  net.mc_forward(b.view(), {}, s);
  mc_statistics(s, 50, mean, var);
  ConstTensor y = net.predict(b.view());
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(var[static_cast<std::size_t>(i)], 0.0f);
    EXPECT_NEAR(mean[static_cast<std::size_t>(i)], y.data[i], 1e-5 * (1 + std::abs(y.data[i])));
  }
}

TEST(PilotNet, MovedAndCopiedNetworksComputeTheSame) {
  ThreadPool pool(2);
  PilotNet a(pool, 5);
  Batch b(2, 1);
  ConstTensor y = a.predict(b.view());
  const std::vector<float> want(y.data, y.data + 2);
  PilotNet moved(std::move(a));
  y = moved.predict(b.view());
  EXPECT_EQ(std::vector<float>(y.data, y.data + 2), want);
  // Copying the parameter arena copies the network (same layout in every PilotNet).
  PilotNet other(pool, 6);
  auto src = moved.parameters().values();
  std::copy(src.begin(), src.end(), other.parameters().values().begin());
  y = other.predict(b.view());
  EXPECT_EQ(std::vector<float>(y.data, y.data + 2), want);
}

// The readers' constructor: the same layout with every weight zero; once the weights are copied in it
// computes what the seeded network does.
TEST(PilotNet, ZeroWeightsConstructorHasTheSameLayoutAndComputesTheSameOnceFilled) {
  ThreadPool pool(1);
  PilotNet seeded(pool, 5), zero(pool, zero_weights);
  ASSERT_EQ(zero.parameters().entries().size(), seeded.parameters().entries().size());
  for (std::size_t e = 0; e < seeded.parameters().entries().size(); ++e) {
    EXPECT_EQ(zero.parameters().entries()[e].name, seeded.parameters().entries()[e].name);
    EXPECT_EQ(zero.parameters().entries()[e].offset, seeded.parameters().entries()[e].offset);
  }
  auto z = zero.parameters().values();
  EXPECT_TRUE(std::all_of(z.begin(), z.end(), [](float v) { return v == 0.0f; }));
  Batch b(2, 1);
  ConstTensor y = seeded.predict(b.view());
  const std::vector<float> want(y.data, y.data + 2);
  auto src = seeded.parameters().values();
  std::copy(src.begin(), src.end(), z.begin());
  y = zero.predict(b.view());
  EXPECT_EQ(std::vector<float>(y.data, y.data + 2), want);
}

TEST(PilotNet, McStatisticsArePopulationMeanAndVariance) {
  std::vector<float> s = {1, 2, 3, 4, 10, 10, 10, 10};
  std::vector<float> mean(2), var(2);
  mc_statistics(s, 4, mean, var);
  EXPECT_FLOAT_EQ(mean[0], 2.5f);
  EXPECT_FLOAT_EQ(var[0], 1.25f);  // (2.25 + 0.25 + 0.25 + 2.25) / 4, not / 3
  EXPECT_FLOAT_EQ(mean[1], 10.0f);
  EXPECT_FLOAT_EQ(var[1], 0.0f);
}

TEST(PilotNet, DropRatesAreRecordedPerSample) {
  ThreadPool pool(2);
  PilotNet net(pool, 2);
  Batch b(2, 3);
  net.forward(b.view(), {DropoutMode::train, 1, 0});
  for (int i = 0; i < 2; ++i) {
    double k1 = 0, k2 = 0;
    for (int p = 0; p < 31 * 98; ++p) k1 += b.keep1[static_cast<std::size_t>(i * 31 * 98 + p)];
    for (int p = 0; p < 14 * 47; ++p) k2 += b.keep2[static_cast<std::size_t>(i * 14 * 47 + p)];
    const double expected = 0.5 * ((1 - k1 / (31 * 98)) + (1 - k2 / (14 * 47)));
    EXPECT_NEAR(net.drop_rate(i).expected, expected, 1e-5);
    EXPECT_NEAR(net.drop_rate(i).realised, expected, 0.05);  // ~3700 pixels: within a few percent
  }
}

}  // namespace
