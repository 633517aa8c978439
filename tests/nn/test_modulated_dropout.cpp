// ModulatedDropout against its definition (docs/method.md, Algorithm 1), not against its own
// output: keep maps against an independent bilinear + min-max implementation, the kept fraction per
// location against K over many draws (binomial tolerance), masks that repeat bit for bit for a seed
// (also with 1 vs 2 threads and across batch positions), F*K exactly in deterministic mode, one mask
// for every channel, no 1/K rescaling, and the recorded drop rates.
#include <gtest/gtest.h>

#include <cmath>

#include "core/nn/activations.hpp"
#include "core/nn/modulated_dropout.hpp"
#include "core/nn/pilotnet.hpp"
#include "core/nn/reference/reference_layers.hpp"
#include "tests/nn/nn_test_support.hpp"

using namespace gd::nn;
using gd::nn::test::random_gaze_map;
using gd::nn::test::random_vector;

namespace {

TEST(Philox, MatchesRandom123KnownAnswers) {
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}), (PhiloxCounter{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, {0xffffffff, 0xffffffff}),
            (PhiloxCounter{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
            (PhiloxCounter{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
  EXPECT_EQ(uniform01(0), 0.0f);
  EXPECT_LT(uniform01(0xffffffffu), 1.0f);
}

// The 16-lane generator is the scalar one (checked above against Random123) in every lane, also
// where the first word wraps around 2^32.
TEST(Philox, SixteenLanesAreTheScalarGeneratorPerCounter) {
  for (PhiloxCounter c : {PhiloxCounter{0, 0, 0, 0}, PhiloxCounter{760, 12, 49, 0xD001},
                          PhiloxCounter{0xfffffff8u, 0xffffffffu, 7, 0xD002}})
    for (PhiloxKey k : {PhiloxKey{0, 0}, PhiloxKey{0xa4093822, 0x299f31d0}}) {
      std::uint32_t out[4][16];
      philox4x32_10_x16(c, k, out);
      for (int l = 0; l < 16; ++l) {
        const PhiloxCounter one = philox4x32_10({c[0] + static_cast<std::uint32_t>(l), c[1], c[2], c[3]}, k);
        for (int j = 0; j < 4; ++j) EXPECT_EQ(out[j][l], one[static_cast<std::size_t>(j)]) << l << " " << j;
      }
    }
}

TEST(KeepMap, MatchesIndependentBilinearAndMinMax) {
  // Several gaze-map sizes onto both dropout layers' sizes (down- and up-sampling).
  for (auto [gh, gw] : {std::pair{66, 200}, {33, 100}, {120, 320}, {7, 9}, {14, 47}}) {
    cv::Mat g = random_gaze_map(gh, gw, static_cast<std::uint64_t>(gh * 1000 + gw));
    std::vector<double> gd(g.begin<float>(), g.end<float>());
    for (auto [h, w] : {std::pair{31, 98}, {14, 47}}) {
      for (float dp : {0.7f, 0.1f}) {
        std::vector<float> k(static_cast<std::size_t>(h * w));
        keep_map_from_gaze(g, dp, h, w, k.data());
        std::vector<double> ref(k.size());
        reference::keep_map<double>(gd.data(), gh, gw, dp, h, w, ref.data());
        double worst = 0, lo = 1, hi = 0;
        for (std::size_t i = 0; i < k.size(); ++i) {
          worst = std::max(worst, std::abs(k[i] - ref[i]));
          lo = std::min<double>(lo, k[i]);
          hi = std::max<double>(hi, k[i]);
        }
        EXPECT_LT(worst, 1e-6) << gh << "x" << gw << " -> " << h << "x" << w;
        EXPECT_NEAR(lo, 1 - dp, 1e-6);
        EXPECT_NEAR(hi, 1.0, 1e-4);
      }
    }
  }
}

TEST(KeepMap, ConstantGazeGivesOneMinusDpEverywhere) {
  for (float value : {0.0f, 1.0f / 13200, 3.5f}) {
    cv::Mat g(66, 200, CV_32F, cv::Scalar(value));
    for (float dp : {0.1f, 0.66f, 0.7f}) {
      std::vector<float> k1(31 * 98), k2(14 * 47);
      pilotnet_keep_maps(g, dp, k1.data(), k2.data());
      for (float k : k1) ASSERT_EQ(k, 1.0f - dp);
      for (float k : k2) ASSERT_EQ(k, 1.0f - dp);
    }
  }
  std::vector<float> k(10);
  constant_keep_map(0.3f, 2, 5, k.data());
  for (float v : k) EXPECT_EQ(v, 1.0f - 0.3f);
}

TEST(KeepMap, PilotNetHelperBuildsBothLayerSizes) {
  cv::Mat g = random_gaze_map(80, 240, 3);
  std::vector<float> k1(31 * 98), k2(14 * 47), e1(k1.size()), e2(k2.size());
  pilotnet_keep_maps(g, 0.7f, k1.data(), k2.data());
  keep_map_from_gaze(g, 0.7f, 31, 98, e1.data());
  keep_map_from_gaze(g, 0.7f, 14, 47, e2.data());
  EXPECT_EQ(k1, e1);
  EXPECT_EQ(k2, e2);
}

// Draws `draws` masks for one (1,1,H,W) keep map in train mode and counts the kept pixels.
std::vector<int> kept_counts(const std::vector<float>& keep, int h, int w, int draws, std::uint64_t seed,
                             ThreadPool& pool) {
  ModulatedDropout md(PilotNet::md1_stream);
  Shape s{1, 1, h, w};
  std::vector<float> ones(s.size(), 1.0f), out(s.size());
  std::vector<int> kept(s.size(), 0);
  for (int d = 0; d < draws; ++d) {
    md.forward({ones.data(), s}, {keep.data(), s}, {out.data(), s},
               {DropoutMode::train, seed, static_cast<std::uint32_t>(d)}, pool);
    for (std::size_t i = 0; i < out.size(); ++i) kept[i] += out[i] == 1.0f;
    // The recorded realised rate is the dropped fraction of this very mask.
    double mean = 0;
    for (float v : out) mean += v;
    EXPECT_NEAR(md.drop_rates()[0].realised, 1.0 - mean / static_cast<double>(out.size()), 1e-6);
  }
  return kept;
}

TEST(ModulatedDropout, KeptFractionPerLocationMatchesK) {
  ThreadPool pool(2);
  const int h = 31, w = 98, draws = 3000;
  cv::Mat g = random_gaze_map(66, 200, 11);
  std::vector<float> keep(static_cast<std::size_t>(h * w));
  keep_map_from_gaze(g, 0.7f, h, w, keep.data());
  auto kept = kept_counts(keep, h, w, draws, 42, pool);
  // Each count is Binomial(draws, K): allow 5 standard deviations per pixel (about 1 false alarm in
  // 1.7 million pixels; the seed is fixed, so the test is deterministic), and check the overall
  // chi-square statistic: sum z^2 / pixels has mean 1 and std sqrt(2/3038) = 0.026.
  double chi2 = 0;
  for (std::size_t i = 0; i < keep.size(); ++i) {
    const double k = keep[i], f = static_cast<double>(kept[i]) / draws;
    const double sd = std::sqrt(k * (1 - k) / draws);
    ASSERT_LE(std::abs(f - k), 5 * sd + 1e-9) << "pixel " << i << " K=" << k << " kept " << f;
    chi2 += (f - k) * (f - k) / (sd * sd);
  }
  chi2 /= static_cast<double>(keep.size());
  EXPECT_GT(chi2, 0.85);
  EXPECT_LT(chi2, 1.15);
}

TEST(ModulatedDropout, UniformKeepMapKeepsOneMinusDpOnAverage) {
  ThreadPool pool(1);
  const int h = 14, w = 47, draws = 2000;
  std::vector<float> keep(static_cast<std::size_t>(h * w), 1.0f - 0.66f);
  auto kept = kept_counts(keep, h, w, draws, 9, pool);
  double total = 0;
  for (int c : kept) total += c;
  const double n = static_cast<double>(draws) * keep.size(), p = 1 - 0.66;
  EXPECT_NEAR(total / n, p, 5 * std::sqrt(p * (1 - p) / n));
}

struct MaskRun {
  std::vector<float> out, mask;
  std::vector<DropRate> rates;
};

MaskRun run_train(ThreadPool& pool, std::uint64_t seed, std::uint32_t pass, const std::vector<float>& f,
                  const std::vector<float>& keep, Shape s, const std::uint32_t* ids = nullptr) {
  ModulatedDropout md(PilotNet::md2_stream);
  MaskRun r;
  r.out.resize(s.size());
  md.forward({f.data(), s}, {keep.data(), {s.n, 1, s.h, s.w}}, {r.out.data(), s}, {DropoutMode::train, seed, pass, ids},
             pool);
  r.mask.assign(md.multiplier().data, md.multiplier().data + md.multiplier().size());
  r.rates.assign(md.drop_rates().begin(), md.drop_rates().end());
  return r;
}

TEST(ModulatedDropout, SeededMasksRepeatBitForBitAlsoAcrossThreadCounts) {
  ThreadPool one(1), two(2);
  Shape s{5, 3, 14, 47};
  auto f = random_vector(s.size(), 1, 0.5f, 2.0f);
  auto keep = random_vector(static_cast<std::size_t>(s.n * s.h * s.w), 2, 0.3f, 1.0f);
  auto a = run_train(two, 1234, 7, f, keep, s);
  auto b = run_train(two, 1234, 7, f, keep, s);
  auto c = run_train(one, 1234, 7, f, keep, s);
  EXPECT_EQ(a.mask, b.mask);
  EXPECT_EQ(a.out, b.out);
  EXPECT_EQ(a.mask, c.mask);
  EXPECT_EQ(a.out, c.out);
  // Another seed or another pass gives another mask.
  EXPECT_NE(a.mask, run_train(two, 1235, 7, f, keep, s).mask);
  EXPECT_NE(a.mask, run_train(two, 1234, 8, f, keep, s).mask);
  // The mask is M = K > U with U from dropout_uniforms (the documented generator).
  const int hw = s.h * s.w;
  std::vector<float> u(static_cast<std::size_t>(hw));
  for (int i = 0; i < s.n; ++i) {
    dropout_uniforms(1234, PilotNet::md2_stream, 7, static_cast<std::uint32_t>(i), hw, u.data());
    for (int p = 0; p < hw; ++p)
      ASSERT_EQ(a.mask[static_cast<std::size_t>(i * hw + p)],
                keep[static_cast<std::size_t>(i * hw + p)] > u[static_cast<std::size_t>(p)] ? 1.0f : 0.0f);
  }
}

TEST(ModulatedDropout, SampleIdKeysTheMaskWhateverTheRow) {
  ThreadPool pool(2);
  Shape s{3, 2, 5, 6};
  auto f = random_vector(s.size(), 1, 0.5f, 2.0f);
  std::vector<float> keep(static_cast<std::size_t>(3 * 30), 0.5f);
  const std::uint32_t ids[3] = {40, 41, 42}, reversed[3] = {42, 41, 40};
  auto a = run_train(pool, 5, 0, f, keep, s, ids);
  auto b = run_train(pool, 5, 0, f, keep, s, reversed);
  for (int p = 0; p < 30; ++p) {
    EXPECT_EQ(a.mask[static_cast<std::size_t>(p)], b.mask[static_cast<std::size_t>(60 + p)]);
    EXPECT_EQ(a.mask[static_cast<std::size_t>(60 + p)], b.mask[static_cast<std::size_t>(p)]);
  }
}

TEST(ModulatedDropout, OneMaskForAllChannelsAndNoRescaling) {
  ThreadPool pool(2);
  Shape s{4, 6, 14, 47};
  auto f = random_vector(s.size(), 3, 0.5f, 2.0f);  // no zeros, so a zero output means dropped
  cv::Mat g = random_gaze_map(66, 200, 4);
  std::vector<float> keep(static_cast<std::size_t>(s.n * s.h * s.w));
  for (int i = 0; i < s.n; ++i) keep_map_from_gaze(g, 0.7f, s.h, s.w, keep.data() + i * s.h * s.w);
  auto r = run_train(pool, 77, 3, f, keep, s);
  const int hw = s.h * s.w;
  int dropped = 0, kept = 0;
  for (int i = 0; i < s.n; ++i)
    for (int p = 0; p < hw; ++p) {
      const float m = r.mask[static_cast<std::size_t>(i * hw + p)];
      ASSERT_TRUE(m == 0.0f || m == 1.0f);
      for (int c = 0; c < s.c; ++c) {
        const std::size_t at = (static_cast<std::size_t>(i) * s.c + c) * hw + p;
        // Kept features are passed through unchanged (no 1/K), dropped ones are exactly 0.
        ASSERT_EQ(r.out[at], m == 1.0f ? f[at] : 0.0f);
      }
      (m == 1.0f ? kept : dropped)++;
    }
  EXPECT_GT(dropped, 0);
  EXPECT_GT(kept, 0);
}

TEST(ModulatedDropout, DeterministicModeIsExactlyFTimesK) {
  ThreadPool pool(2);
  Shape s{3, 5, 31, 98};
  auto f = random_vector(s.size(), 8);
  std::vector<float> keep(static_cast<std::size_t>(s.n * s.h * s.w));
  for (int i = 0; i < s.n; ++i)
    keep_map_from_gaze(random_gaze_map(66, 200, 20 + i), 0.7f, s.h, s.w, keep.data() + i * s.h * s.w);
  ModulatedDropout md(1);
  std::vector<float> out(s.size());
  md.forward({f.data(), s}, {keep.data(), {s.n, 1, s.h, s.w}}, {out.data(), s}, {DropoutMode::deterministic}, pool);
  const int hw = s.h * s.w;
  for (int i = 0; i < s.n; ++i) {
    double ksum = 0;
    for (int p = 0; p < hw; ++p) ksum += keep[static_cast<std::size_t>(i * hw + p)];
    for (int c = 0; c < s.c; ++c)
      for (int p = 0; p < hw; ++p) {
        const std::size_t at = (static_cast<std::size_t>(i) * s.c + c) * hw + p;
        ASSERT_EQ(out[at], f[at] * keep[static_cast<std::size_t>(i * hw + p)]);
      }
    // Expected drop rate 1 - mean K; deterministic mode draws nothing, so realised = expected.
    EXPECT_NEAR(md.drop_rates()[static_cast<std::size_t>(i)].expected, 1 - ksum / hw, 1e-6);
    EXPECT_EQ(md.drop_rates()[static_cast<std::size_t>(i)].realised,
              md.drop_rates()[static_cast<std::size_t>(i)].expected);
  }
  // Backward multiplies by K as well.
  auto dy = random_vector(s.size(), 9);
  std::vector<float> dx(s.size());
  md.backward({dy.data(), s}, {dx.data(), s}, pool);
  for (int i = 0; i < s.n; ++i)
    for (int c = 0; c < s.c; ++c)
      for (int p = 0; p < hw; ++p) {
        const std::size_t at = (static_cast<std::size_t>(i) * s.c + c) * hw + p;
        ASSERT_EQ(dx[at], dy[at] * keep[static_cast<std::size_t>(i * hw + p)]);
      }
}

TEST(ModulatedDropout, FrozenModeRepeatsTheLastMaskAndTrainBackwardUsesIt) {
  ThreadPool pool(2);
  Shape s{2, 3, 6, 7};
  auto f = random_vector(s.size(), 1, 0.5f, 2.0f);
  auto keep = random_vector(static_cast<std::size_t>(2 * 42), 2, 0.3f, 1.0f);
  ModulatedDropout md(3);
  std::vector<float> a(s.size()), b(s.size());
  md.forward({f.data(), s}, {keep.data(), {2, 1, 6, 7}}, {a.data(), s}, {DropoutMode::train, 5, 1}, pool);
  md.forward({f.data(), s}, {keep.data(), {2, 1, 6, 7}}, {b.data(), s}, {DropoutMode::frozen}, pool);
  EXPECT_EQ(a, b);
  auto dy = random_vector(s.size(), 3);
  std::vector<float> dx(s.size());
  md.backward({dy.data(), s}, {dx.data(), s}, pool);
  for (std::size_t i = 0; i < dx.size(); ++i) EXPECT_EQ(dx[i], a[i] == 0.0f ? 0.0f : dy[i]);
}

TEST(ModulatedDropout, RowsFormReadsSharedInputsWithPerRowKeys) {
  // forward_rows (used by MC dropout) equals forward on an explicitly replicated batch.
  ThreadPool pool(2);
  Shape s{2, 3, 5, 6};
  auto f = random_vector(s.size(), 1);
  auto keep = random_vector(static_cast<std::size_t>(2 * 30), 2, 0.3f, 1.0f);
  std::vector<DropoutRow> rows = {{0, 0, 0, 10}, {0, 0, 1, 10}, {1, 1, 0, 11}, {1, 1, 1, 11}};
  ModulatedDropout md(4);
  std::vector<float> out(4 * s.sample_size());
  md.forward_rows({f.data(), s}, {keep.data(), {2, 1, 5, 6}}, rows, {out.data(), s.with_n(4)}, DropoutMode::mc, 8,
                  pool);
  for (int r = 0; r < 4; ++r) {
    const int img = rows[static_cast<std::size_t>(r)].input;
    const std::uint32_t id = rows[static_cast<std::size_t>(r)].sample;
    ModulatedDropout single(4);
    std::vector<float> o(s.sample_size());
    single.forward({f.data() + img * s.sample_size(), s.with_n(1)}, {keep.data() + img * 30, {1, 1, 5, 6}},
                   {o.data(), s.with_n(1)}, {DropoutMode::mc, 8, rows[static_cast<std::size_t>(r)].pass, &id}, pool);
    for (std::size_t i = 0; i < o.size(); ++i) ASSERT_EQ(out[r * s.sample_size() + i], o[i]);
  }
}

}  // namespace

namespace {

// The fused dropout + ReLU backward equals the two layers' backward passes one after the other.
TEST(ModulatedDropout, BackwardThroughReluEqualsBothBackwards) {
  using namespace gd::nn;
  ThreadPool pool(2);
  const Shape fs{3, 4, 5, 7}, ms{3, 1, 5, 7};
  auto x = gd::nn::test::random_vector(fs.size(), 1), g = gd::nn::test::random_vector(fs.size(), 2);
  auto k = gd::nn::test::random_vector(ms.size(), 3, 0.3f, 1.0f);
  std::vector<float> a(fs.size()), d(fs.size());
  ReLU relu;
  relu.forward({x.data(), fs}, {a.data(), fs}, pool);
  for (DropoutMode mode : {DropoutMode::train, DropoutMode::deterministic}) {
    ModulatedDropout md(5);
    md.forward({a.data(), fs}, {k.data(), ms}, {d.data(), fs}, {mode, 9, 1}, pool);
    std::vector<float> two(fs.size()), one(fs.size());
    md.backward({g.data(), fs}, {two.data(), fs}, pool);
    relu.backward({a.data(), fs}, {a.data(), fs}, {two.data(), fs}, {two.data(), fs}, pool);
    md.backward_through_relu({g.data(), fs}, {a.data(), fs}, {one.data(), fs}, pool);
    EXPECT_EQ(one, two);
    int zero = 0;
    for (float v : one) zero += v == 0.0f;
    EXPECT_GT(zero, 0);
  }
}

}  // namespace
