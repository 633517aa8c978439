// The gaze network (core/nn/gaze_net.hpp): shapes and parameter counts, the Pix2Pix losses against their
// references and finite differences, both networks against a double composition of the reference layers
// (forward, and every parameter gradient and d/dmaps against its central differences), independence of the batch and
// the thread count, decoder dropout in training only, and a tiny overfit: the L1 loss falls on 4 frames, with and
// without the GAN.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <random>

#include "core/nn/adam.hpp"
#include "core/nn/counter_rng.hpp"
#include "core/nn/gaze_loss.hpp"
#include "core/nn/gaze_net.hpp"
#include "core/nn/reference/reference_gaze_layers.hpp"
#include "core/nn/reference/reference_layers.hpp"
#include "tests/nn/nn_test_support.hpp"

using namespace gd::nn;
using gd::nn::test::dot;
using gd::nn::test::random_vector;

namespace {

GazeNetConfig tiny() { return test::tiny_gaze_config(); }

TEST(GazeNet, DefaultShapesAndParameterCount) {
  ThreadPool pool(2);
  GazeGenerator g(pool);
  // 452,417 = sum over enc1..5 of Cin*Cout*16 + Cout, dec1..5 likewise, plus 2C per instance norm.
  EXPECT_EQ(g.parameters().parameter_count(), 452417u);
  EXPECT_LT(g.parameters().parameter_count() * 4, 2'000'000u) << "the model file must stay under 2 MB";
  EXPECT_EQ(g.parameters().entries().front().name, "enc1.weight");
  EXPECT_EQ(g.parameters().find("dec1.weight")->dims, (std::vector<int>{32, 1, 4, 4}));  // (Cin, Cout, K, K)
  EXPECT_EQ(g.parameters().find("dec4.weight")->dims, (std::vector<int>{128, 64, 4, 4}));
  // Norms start as the identity transform (torch's init).
  const float* gamma = g.parameters().value(g.parameters().id_of("enc2_norm.weight"));
  const float* beta = g.parameters().value(g.parameters().id_of("enc2_norm.bias"));
  EXPECT_EQ(gamma[0], 1.0f);
  EXPECT_EQ(beta[5], 0.0f);
  auto x = random_vector(2 * 64 * 128, 3);
  ConstTensor y = g.predict({x.data(), g.input_shape(2)});
  EXPECT_EQ(y.shape, (Shape{2, 1, 64, 128}));
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_TRUE(y.data[i] > 0.0f && y.data[i] < 1.0f) << i;
  PatchDiscriminator d(pool);
  EXPECT_EQ(d.parameters().parameter_count(), 42801u);
  EXPECT_EQ(d.output_shape(2), (Shape{2, 1, 7, 15}));
  ConstTensor z = d.forward({x.data(), g.input_shape(2)}, y);
  EXPECT_EQ(z.shape, (Shape{2, 1, 7, 15}));
  EXPECT_EQ(check_gaze_net_config(GazeNetConfig{}), "");
  GazeNetConfig bad;
  bad.height = 50;
  EXPECT_NE(check_gaze_net_config(bad).find("height: expected a multiple of 32"), std::string::npos);
}

// The readers' constructor: the same layout with every weight zero (norms too); filled with the seeded
// generator's weights it computes the same maps.
TEST(GazeNet, ZeroWeightsGeneratorHasTheSameLayoutAndComputesTheSameOnceFilled) {
  ThreadPool pool(1);
  GazeGenerator seeded(pool, tiny(), 3), zero(pool, tiny(), zero_weights);
  ASSERT_EQ(zero.parameters().entries().size(), seeded.parameters().entries().size());
  for (std::size_t e = 0; e < seeded.parameters().entries().size(); ++e)
    EXPECT_EQ(zero.parameters().entries()[e].offset, seeded.parameters().entries()[e].offset);
  auto z = zero.parameters().values();
  EXPECT_TRUE(std::all_of(z.begin(), z.end(), [](float v) { return v == 0.0f; }));
  auto x = random_vector(static_cast<std::size_t>(tiny().height) * tiny().width, 4);
  ConstTensor y = seeded.predict({x.data(), seeded.input_shape(1)});
  const std::vector<float> want(y.data, y.data + y.size());
  auto src = seeded.parameters().values();
  std::copy(src.begin(), src.end(), z.begin());
  y = zero.predict({x.data(), zero.input_shape(1)});
  EXPECT_EQ(std::vector<float>(y.data, y.data + y.size()), want);
}

TEST(GazeNet, LossesMatchReferencesAndFiniteDifferences) {
  const Shape s{2, 1, 3, 5};
  auto y = random_vector(s.size(), 1, 0.0f, 1.0f), t = random_vector(s.size(), 2, 0.0f, 1.0f);
  std::vector<float> dy(s.size()), dy_ref(s.size());
  const double l = l1_loss({y.data(), s}, t.data(), {dy.data(), s}, 100.0f);
  const float l_ref = reference::l1_loss(y.data(), t.data(), y.size(), dy_ref.data());
  EXPECT_NEAR(l, l_ref, 1e-6);
  for (std::size_t i = 0; i < dy.size(); ++i) EXPECT_FLOAT_EQ(dy[i], 100.0f * dy_ref[i]);
  auto z = random_vector(s.size(), 3, -30.0f, 30.0f);  // large logits: no overflow
  for (float label : {0.0f, 1.0f}) {
    std::vector<float> dz(s.size());
    const double b = bce_with_logits_loss({z.data(), s}, label, {dz.data(), s}, 0.5f);
    std::vector<double> zd(z.begin(), z.end()), dzd(z.size());
    const double b_ref = reference::bce_with_logits(zd.data(), static_cast<double>(label), zd.size(), dzd.data());
    EXPECT_NEAR(b, b_ref, 1e-6 * std::max(1.0, b_ref));
    for (std::size_t i = 0; i < z.size(); ++i) {
      EXPECT_NEAR(dz[i], 0.5 * dzd[i], 1e-7);
      // central difference of the double reference
      std::vector<double> p = zd, m = zd;
      p[i] += 1e-6;
      m[i] -= 1e-6;
      const double num = (reference::bce_with_logits<double>(p.data(), label, p.size(), nullptr) -
                          reference::bce_with_logits<double>(m.data(), label, m.size(), nullptr)) /
                         2e-6;
      EXPECT_NEAR(dzd[i], num, 1e-6);
    }
  }
  // The BCE of a logit 0 is log 2 whatever the label.
  float zero = 0;
  EXPECT_NEAR(bce_with_logits_loss({&zero, {1, 1, 1, 1}}, 1.0f, {}), std::log(2.0), 1e-7);
}

// The generator and the discriminator in double from core/nn/reference (plain loops), with the
// decoder-dropout masks drawn by the documented rule (Philox counter (i/4, sample, pass, stream)), so
// that the float networks' forward and backward are checked against an independent composition and
// central differences in double (h = 1e-6: no ReLU kink is crossed, unlike float differences).
using Params = std::map<std::string, std::vector<double>>;

Params double_params(const ParameterArena& a) {
  Params p;
  for (std::size_t i = 0; i < a.entries().size(); ++i)
    p[a.entries()[i].name] = gd::nn::test::to_double(a.value({static_cast<int>(i)}), a.entries()[i].count);
  return p;
}

struct Planes {
  std::vector<double> v;
  int n, c, h, w;
};

Planes conv_s(const Planes& x, const Params& p, const std::string& name, int cout, int stride) {
  using namespace gd::nn::reference;
  std::vector<double> xp(static_cast<std::size_t>(x.n) * x.c * (x.h + 2) * (x.w + 2));
  pad2d_forward(x.v.data(), x.n, x.c, x.h, x.w, 1, xp.data());
  const int oh = (x.h + 2 - 4) / stride + 1, ow = (x.w + 2 - 4) / stride + 1;
  Planes y{std::vector<double>(static_cast<std::size_t>(x.n) * cout * oh * ow), x.n, cout, oh, ow};
  conv2d_forward(xp.data(), x.n, x.c, x.h + 2, x.w + 2, p.at(name + ".weight").data(), p.at(name + ".bias").data(),
                 cout, 4, stride, y.v.data());
  return y;
}

void norm(Planes& x, const Params& p, const std::string& name) {
  std::vector<double> y(x.v.size());
  gd::nn::reference::instance_norm_forward(x.v.data(), x.n, x.c, x.h * x.w, p.at(name + ".weight").data(),
                                           p.at(name + ".bias").data(), 1e-5, y.data());
  x.v = std::move(y);
}

void lrelu(Planes& x) { gd::nn::reference::leaky_relu_forward(x.v.data(), x.v.size(), 0.2, x.v.data()); }
void relu(Planes& x) { gd::nn::reference::relu_forward(x.v.data(), x.v.size(), x.v.data()); }

void reference_dropout(Planes& x, const DropoutControl& c, std::uint32_t stream) {
  if (c.mode != DropoutMode::train) return;
  const std::size_t per = static_cast<std::size_t>(x.c) * x.h * x.w;
  std::vector<double> m(x.v.size());
  for (int s = 0; s < x.n; ++s)
    for (std::size_t i = 0; i < per; ++i) {
      const PhiloxCounter r = philox4x32_10(
          {static_cast<std::uint32_t>(i / 4), static_cast<std::uint32_t>(s), c.pass, stream}, philox_key(c.seed));
      m[s * per + i] = uniform01(r[i % 4]) >= 0.5f ? 2.0 : 0.0;
    }
  gd::nn::reference::dropout_forward(x.v.data(), m.data(), x.v.size(), x.v.data());
}

std::vector<double> reference_generator(const GazeNetConfig& c, const Params& p, const std::vector<double>& x, int n,
                                        const DropoutControl& control) {
  using namespace gd::nn::reference;
  std::vector<Planes> a;
  Planes cur{x, n, 1, c.height, c.width};
  for (int i = 0; i < 5; ++i) {
    const std::string name = "enc" + std::to_string(i + 1);
    cur = conv_s(cur, p, name, c.widths[static_cast<std::size_t>(i)], 2);
    if (i >= 1 && i <= 3) norm(cur, p, name + "_norm");
    if (i == 4)
      relu(cur);
    else
      lrelu(cur);
    a.push_back(cur);
  }
  for (int i = 4; i >= 0; --i) {
    const std::string name = "dec" + std::to_string(i + 1);
    const int cout = i == 0 ? 1 : c.widths[static_cast<std::size_t>(i - 1)];
    Planes u{std::vector<double>(static_cast<std::size_t>(n) * cout * cur.h * 2 * cur.w * 2), n, cout, cur.h * 2,
             cur.w * 2};
    conv_transpose2d_forward(cur.v.data(), n, cur.c, cur.h, cur.w, p.at(name + ".weight").data(),
                             p.at(name + ".bias").data(), cout, 4, 2, 1, u.v.data());
    if (i == 0) {
      sigmoid_forward(u.v.data(), u.v.size(), u.v.data());
      return u.v;
    }
    norm(u, p, name + "_norm");
    relu(u);
    if (i >= 3) reference_dropout(u, control, GazeGenerator::dropout_stream + static_cast<std::uint32_t>(i + 1));
    const Planes& skip = a[static_cast<std::size_t>(i - 1)];
    cur = Planes{std::vector<double>(skip.v.size() + u.v.size()), n, skip.c + u.c, u.h, u.w};
    concat_forward(skip.v.data(), u.v.data(), n, skip.c, u.c, u.h * u.w, cur.v.data());
  }
  return {};
}

std::vector<double> reference_discriminator(const GazeNetConfig& c, const Params& p, const std::vector<double>& x,
                                            const std::vector<double>& m, int n) {
  Planes cur{std::vector<double>(x.size() * 2), n, 2, c.height, c.width};
  gd::nn::reference::concat_forward(x.data(), m.data(), n, 1, 1, c.height * c.width, cur.v.data());
  for (int k = 0; k < 4; ++k) {
    const std::string name = "conv" + std::to_string(k + 1);
    cur = conv_s(cur, p, name, k == 3 ? 1 : c.disc_widths[static_cast<std::size_t>(k)], k == 3 ? 1 : 2);
    if (k == 3) break;
    if (k >= 1) norm(cur, p, name + "_norm");
    lrelu(cur);
  }
  return cur.v;
}

// The float network's gradient of L = sum(r * y) against central differences of the double reference,
// along a random direction of each parameter tensor.
void check_parameter_gradients(const ParameterArena& a, const std::function<double(const Params&)>& loss,
                               const std::string& what) {
  const Params base = double_params(a);
  for (std::size_t e = 0; e < a.entries().size(); ++e) {
    const ParamInfo& info = a.entries()[e];
    auto d = random_vector(info.count, 500 + e);
    Params plus = base, minus = base;
    double analytic = 0, scale = 0;
    const float* g = a.grad({static_cast<int>(e)});
    for (std::size_t i = 0; i < info.count; ++i) {
      plus[info.name][i] += 1e-6 * d[i];
      minus[info.name][i] -= 1e-6 * d[i];
      analytic += static_cast<double>(g[i]) * d[i];
      scale += std::abs(static_cast<double>(g[i]) * d[i]);
    }
    const double numeric = (loss(plus) - loss(minus)) / 2e-6;
    // The absolute term covers float rounding of gradients that are exactly 0 (a bias before an instance
    // norm is cancelled by its mean: the float sum of its gradient is ~1e-6, the double one ~1e-9).
    EXPECT_NEAR(analytic, numeric, 1e-3 * scale + 1e-4 * std::abs(numeric) + 1e-5) << what << " " << info.name;
  }
}

TEST(GazeNet, GeneratorMatchesTheDoubleReferenceAndFiniteDifferences) {
  ThreadPool pool(2);
  const GazeNetConfig c = tiny();
  GazeGenerator g(pool, c, 7);
  // Norm parameters away from their identity init, so that gamma and beta are really exercised.
  auto& a = g.parameters();
  for (const char* name : {"enc2_norm.weight", "dec3_norm.weight", "dec5_norm.bias", "enc4_norm.bias"}) {
    const ParamInfo* p = a.find(name);
    auto v = random_vector(p->count, 9, 0.5f, 1.5f);
    std::copy(v.begin(), v.end(), a.value(a.id_of(name)));
  }
  const int n = 2;
  auto x = random_vector(static_cast<std::size_t>(n) * c.height * c.width, 11);
  auto r = random_vector(x.size(), 12);
  const auto xd = gd::nn::test::to_double(x), rd = gd::nn::test::to_double(r);
  for (DropoutMode mode : {DropoutMode::deterministic, DropoutMode::train}) {
    const char* what = mode == DropoutMode::train ? "train" : "deterministic";
    const DropoutControl control{mode, 99, 5};
    a.zero_grad();
    ConstTensor y = g.forward({x.data(), g.input_shape(n)}, control);
    const auto want = reference_generator(c, double_params(a), xd, n, control);
    ASSERT_EQ(want.size(), y.size());
    EXPECT_LT(gd::nn::test::nmse(y.data, want.data(), want.size()), 1e-10) << what << " forward";
    g.backward({r.data(), g.input_shape(n)});
    check_parameter_gradients(
        a, [&](const Params& p) { return dot(rd, reference_generator(c, p, xd, n, control)); }, what);
  }
}

TEST(GazeNet, DiscriminatorMatchesTheDoubleReferenceAndFiniteDifferences) {
  ThreadPool pool(2);
  const GazeNetConfig c = tiny();
  PatchDiscriminator d(pool, c, 3);
  const int n = 3;
  const Shape in{n, 1, c.height, c.width};
  auto x = random_vector(in.size(), 21), m = random_vector(in.size(), 22, 0.0f, 1.0f);
  auto r = random_vector(d.output_shape(n).size(), 23);
  const auto xd = gd::nn::test::to_double(x), md = gd::nn::test::to_double(m), rd = gd::nn::test::to_double(r);
  d.parameters().zero_grad();
  ConstTensor z = d.forward({x.data(), in}, {m.data(), in});
  const auto want = reference_discriminator(c, double_params(d.parameters()), xd, md, n);
  ASSERT_EQ(want.size(), z.size());
  EXPECT_LT(gd::nn::test::nmse(z.data, want.data(), want.size()), 1e-10);
  std::vector<float> dmap(in.size());
  d.backward({r.data(), d.output_shape(n)}, {dmap.data(), in});
  check_parameter_gradients(
      d.parameters(), [&](const Params& p) { return dot(rd, reference_discriminator(c, p, xd, md, n)); },
      "discriminator");
  // d/dmaps along a direction, and per coordinate at a few pixels.
  const Params p = double_params(d.parameters());
  auto dir = gd::nn::test::to_double(random_vector(in.size(), 24));
  auto at = [&](double h, const std::vector<double>& direction) {
    std::vector<double> mm = md;
    for (std::size_t i = 0; i < mm.size(); ++i) mm[i] += h * direction[i];
    return dot(rd, reference_discriminator(c, p, xd, mm, n));
  };
  double analytic = 0, scale = 0;
  for (std::size_t i = 0; i < dir.size(); ++i) {
    analytic += dmap[i] * dir[i];
    scale += std::abs(dmap[i] * dir[i]);
  }
  EXPECT_NEAR(analytic, (at(1e-6, dir) - at(-1e-6, dir)) / 2e-6, 1e-3 * scale + 1e-7);
  for (std::size_t i : {std::size_t{0}, std::size_t{777}, in.size() - 1}) {
    std::vector<double> e(in.size(), 0.0);
    e[i] = 1;
    EXPECT_NEAR(dmap[i], (at(1e-6, e) - at(-1e-6, e)) / 2e-6, 1e-3 * std::abs(dmap[i]) + 1e-7) << "dmap[" << i << "]";
  }
  // Without dmaps the parameter gradients are the same.
  std::vector<float> with(d.parameters().grads().begin(), d.parameters().grads().end());
  d.parameters().zero_grad();
  d.forward({x.data(), in}, {m.data(), in});
  d.backward({r.data(), d.output_shape(n)}, Tensor{});
  EXPECT_TRUE(std::equal(with.begin(), with.end(), d.parameters().grads().begin()));
  // The maps' gradient alone is backward()'s bit for bit, and adds nothing to the convolutions'
  // weight and bias gradients (the norms' are still added).
  d.parameters().zero_grad();
  d.forward({x.data(), in}, {m.data(), in});
  std::vector<float> dmap_alone(in.size());
  d.backward_maps_only({r.data(), d.output_shape(n)}, {dmap_alone.data(), in});
  EXPECT_EQ(0, std::memcmp(dmap.data(), dmap_alone.data(), sizeof(float) * dmap.size()));
  for (const auto& e : d.parameters().entries()) {
    if (e.name.find("norm") != std::string::npos) continue;
    for (float v : d.parameters().grads().subspan(e.offset, e.count)) ASSERT_EQ(v, 0.0f) << e.name;
  }
}

TEST(GazeNet, AFramesMapDoesNotDependOnItsBatchOrTheThreadCount) {
  ThreadPool one(1), two(2);
  GazeGenerator g(two, tiny(), 5);
  const GazeNetConfig c = tiny();
  const std::size_t per = static_cast<std::size_t>(c.height) * c.width;
  auto x = random_vector(5 * per, 31);
  std::vector<float> batch(g.predict({x.data(), g.input_shape(5)}).data,
                           g.predict({x.data(), g.input_shape(5)}).data + 5 * per);
  for (int i = 0; i < 5; ++i) {
    ConstTensor alone = g.predict({x.data() + i * per, g.input_shape(1)});
    EXPECT_LT(gd::nn::test::max_abs_diff(alone.data, batch.data() + i * per, per), 1e-6) << "frame " << i;
  }
  g.set_pool(one);
  ConstTensor y1 = g.predict({x.data(), g.input_shape(5)});
  EXPECT_TRUE(std::equal(batch.begin(), batch.end(), y1.data)) << "1 vs 2 threads";
}

TEST(GazeNet, DecoderDropoutActsInTrainingOnlyAndRepeatsBySeed) {
  ThreadPool pool(2);
  GazeGenerator g(pool, tiny(), 5);
  const std::size_t per = 32 * 64;
  auto x = random_vector(2 * per, 41);
  auto run = [&](DropoutControl c) {
    ConstTensor y = g.forward({x.data(), g.input_shape(2)}, c);
    return std::vector<float>(y.data, y.data + y.size());
  };
  auto det = run({DropoutMode::deterministic});
  auto a = run({DropoutMode::train, 1, 0}), b = run({DropoutMode::train, 1, 0}),
       other = run({DropoutMode::train, 1, 1});
  EXPECT_EQ(a, b);
  EXPECT_NE(a, det);
  EXPECT_NE(a, other);
  EXPECT_EQ(run({DropoutMode::deterministic}), det);
}

// Four frames with a bright blob whose position is the target's: the L1 loss must fall well below the
// loss of the initial network, for L1 alone and for the Pix2Pix objective.
TEST(GazeNet, TinyOverfitOnFourFrames) {
  const GazeNetConfig c = [] {
    GazeNetConfig t;
    t.height = 32;
    t.width = 64;
    t.widths = {8, 8, 16, 16, 16};
    t.disc_widths = {8, 8, 16};
    return t;
  }();
  const int n = 4;
  const std::size_t per = static_cast<std::size_t>(c.height) * c.width;
  std::vector<float> x(n * per), target(n * per);
  for (int s = 0; s < n; ++s) {
    const double cx = 10 + 14 * s, cy = 8 + 4 * s;
    for (int i = 0; i < c.height; ++i)
      for (int j = 0; j < c.width; ++j) {
        const double d2 = (j - cx) * (j - cx) + (i - cy) * (i - cy);
        target[s * per + i * c.width + j] = static_cast<float>(std::exp(-d2 / (2 * 9.0)));
        x[s * per + i * c.width + j] = static_cast<float>(std::exp(-d2 / (2 * 25.0)) * 2 - 1);
      }
  }
  for (bool gan : {false, true}) {
    ThreadPool pool(2);
    GazeGenerator g(pool, c, 1);
    PatchDiscriminator d(pool, c, 2);
    Adam opt_g(g.parameters(), {1e-3f, 0.5f}), opt_d(d.parameters(), {1e-3f, 0.5f});
    const Shape s = g.input_shape(n), ds = d.output_shape(n);
    std::vector<float> dmap(s.size()), dgan(s.size()), dz(ds.size());
    double first = 0, last = 0;
    for (int step = 0; step < 80; ++step) {
      ConstTensor y = g.forward({x.data(), s}, {DropoutMode::train, 3, static_cast<std::uint32_t>(step)});
      std::vector<float> fake(y.data, y.data + y.size());
      if (gan) {
        d.parameters().zero_grad();
        ConstTensor zr = d.forward({x.data(), s}, {target.data(), s});
        bce_with_logits_loss(zr, 1.0f, {dz.data(), ds}, 0.5f);
        d.backward({dz.data(), ds}, {});
        ConstTensor zf = d.forward({x.data(), s}, {fake.data(), s});
        bce_with_logits_loss(zf, 0.0f, {dz.data(), ds}, 0.5f);
        d.backward({dz.data(), ds}, {});
        opt_d.step(d.parameters());
      }
      g.parameters().zero_grad();
      const double l1 = l1_loss({fake.data(), s}, target.data(), {dmap.data(), s}, gan ? 100.0f : 1.0f);
      if (gan) {
        ConstTensor z = d.forward({x.data(), s}, {fake.data(), s});
        bce_with_logits_loss(z, 1.0f, {dz.data(), ds});
        d.backward({dz.data(), ds}, {dgan.data(), s});
        for (std::size_t i = 0; i < dmap.size(); ++i) dmap[i] += dgan[i];
      }
      // The generator's activations are still those of its forward (the discriminator has its own).
      g.backward({dmap.data(), s});
      opt_g.step(g.parameters());
      if (step == 0) first = l1;
      last = l1;
    }
    std::printf("tiny overfit (%s): L1 %.4f -> %.4f\n", gan ? "Pix2Pix" : "L1 only", first, last);
    EXPECT_LT(last, 0.35 * first) << (gan ? "Pix2Pix" : "L1 only");
  }
}

}  // namespace
