// Adam against hand-computed steps: the first step by hand (numbers in the comments), then several
// steps against the textbook formulas evaluated in double, for no, L2 and decoupled weight decay.
#include <gtest/gtest.h>

#include <cmath>

#include "core/nn/adam.hpp"

using namespace gd::nn;

namespace {

struct TwoTensors {
  ParameterArena arena;
  ParamId a, b;
  TwoTensors() {
    a = arena.declare("a", {3}, 1);
    b = arena.declare("b", {2}, 1);
    arena.allocate();
  }
};

TEST(Adam, FirstStepByHand) {
  TwoTensors s;
  s.arena.value(s.a)[0] = 1.0f;
  s.arena.grad(s.a)[0] = 0.5f;
  Adam adam(s.arena, {0.1f});
  adam.step(s.arena);
  // m = 0.1*0.5 = 0.05, v = 0.001*0.25 = 0.00025; m^ = 0.05/0.1 = 0.5, v^ = 0.00025/0.001 = 0.25;
  // p = 1 - 0.1 * 0.5 / (sqrt(0.25) + 1e-8) = 1 - 0.1 * 0.99999998 = 0.900000002
  EXPECT_NEAR(s.arena.value(s.a)[0], 0.9f, 1e-7);
  EXPECT_NEAR(adam.first_moment()[0], 0.05, 1e-7);
  EXPECT_NEAR(adam.second_moment()[0], 0.00025, 1e-8);  // float (1 - 0.999) rounds
  EXPECT_EQ(adam.steps(), 1);
  // A parameter with zero gradient does not move (also the arena's padding).
  EXPECT_EQ(s.arena.value(s.b)[0], 0.0f);
  for (std::size_t i = 3; i < 16; ++i) EXPECT_EQ(s.arena.values()[i], 0.0f);
}

void compare_with_formula(WeightDecay decay) {
  TwoTensors s;
  const float p0[5] = {0.3f, -1.2f, 2.0f, 0.05f, -0.7f};
  float* pa = s.arena.value(s.a);
  float* pb = s.arena.value(s.b);
  for (int i = 0; i < 3; ++i) pa[i] = p0[i];
  for (int i = 0; i < 2; ++i) pb[i] = p0[3 + i];
  AdamOptions o{2e-3f, 0.8f, 0.95f, 1e-6f, decay, decay == WeightDecay::none ? 0.0f : 0.1f};
  Adam adam(s.arena, o);
  double p[5], m[5] = {}, v[5] = {};
  for (int i = 0; i < 5; ++i) p[i] = p0[i];
  for (int t = 1; t <= 4; ++t) {
    double g[5];
    for (int i = 0; i < 5; ++i) g[i] = std::sin(1.7 * t + i) * (i + 1);  // changing gradients
    for (int i = 0; i < 3; ++i) s.arena.grad(s.a)[i] = static_cast<float>(g[i]);
    for (int i = 0; i < 2; ++i) s.arena.grad(s.b)[i] = static_cast<float>(g[3 + i]);
    adam.step(s.arena);
    for (int i = 0; i < 5; ++i) {
      double gi = static_cast<float>(g[i]);
      if (decay == WeightDecay::l2) gi += o.weight_decay * p[i];
      if (decay == WeightDecay::decoupled) p[i] -= static_cast<double>(o.learning_rate) * o.weight_decay * p[i];
      m[i] = 0.8 * m[i] + 0.2 * gi;
      v[i] = 0.95 * v[i] + 0.05 * gi * gi;
      const double mhat = m[i] / (1 - std::pow(0.8, t)), vhat = v[i] / (1 - std::pow(0.95, t));
      p[i] -= static_cast<double>(o.learning_rate) * mhat / (std::sqrt(vhat) + 1e-6);
    }
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(pa[i], p[i], 2e-6) << "step " << t << " a[" << i << "]";
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(pb[i], p[3 + i], 2e-6) << "step " << t << " b[" << i << "]";
  }
}

TEST(Adam, MatchesFormulaWithoutWeightDecay) { compare_with_formula(WeightDecay::none); }
TEST(Adam, MatchesFormulaWithL2WeightDecay) { compare_with_formula(WeightDecay::l2); }
TEST(Adam, MatchesFormulaWithDecoupledWeightDecay) { compare_with_formula(WeightDecay::decoupled); }

TEST(Adam, DecaysDifferInTheRightDirection) {
  // With a zero gradient, decoupled decay shrinks p by lr*wd*p; L2 decay feeds wd*p through the moments
  // (a full normalised step of lr on the first step).
  for (WeightDecay d : {WeightDecay::decoupled, WeightDecay::l2}) {
    TwoTensors s;
    s.arena.value(s.a)[0] = 2.0f;
    Adam adam(s.arena, {0.01f, 0.9f, 0.999f, 1e-8f, d, 0.5f});
    adam.step(s.arena);
    EXPECT_NEAR(s.arena.value(s.a)[0], d == WeightDecay::decoupled ? 2.0f - 0.01f * 0.5f * 2.0f : 2.0f - 0.01f, 1e-6);
  }
}

}  // namespace
