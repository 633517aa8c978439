// KL, CC, NSS, SIM and AUC-Judd on tiny maps worked out by hand (in the comments), the edge cases of
// saliency_metrics.hpp, the bilinear resize, the fixation rounding rule, and refused input.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/gaze/saliency_metrics.hpp"
#include "core/util/problem.hpp"

using namespace gd;

namespace {

cv::Mat m2(double a, double b, double c, double d) { return (cv::Mat_<double>(2, 2) << a, b, c, d); }

bool has_issue(const MetricResult& r, SaliencyIssue issue) {
  for (const auto& w : r.warnings)
    if (w.issue == issue) return true;
  return false;
}

// Q = [1 0; 0 1] (real), P = [1 1; 0 2] (estimated); fixations at pixels (0,0) and (1,1).
struct TwoByTwo : ::testing::Test {
  cv::Mat q = m2(1, 0, 0, 1), p = m2(1, 1, 0, 2);
  FixationMap fix = fixation_map(std::vector<NormalisedPoint>{{0.25, 0.25}, {0.75, 0.75}}, 2, 2);
};

TEST_F(TwoByTwo, KullbackLeibler) {
  // Q/sum = [.5 0; 0 .5], P/sum = [.25 .25; 0 .5].
  // KL = .5 log(.5/.25) + .5 log(.5/.5) + 0 + 0 = .5 ln 2 (the eps terms are ~1e-16 relative).
  MetricResult r = kl_divergence(q, p);
  ASSERT_TRUE(r.value);
  EXPECT_NEAR(*r.value, 0.5 * std::log(2.0), 1e-14);
  EXPECT_TRUE(r.warnings.empty());
}

TEST_F(TwoByTwo, Correlation) {
  // Q/sum - mean = [.25 -.25; -.25 .25], P/sum - mean = [0 0; -.25 .25].
  // cov = .0625 + .0625 = .125; ss_Q = .25, ss_P = .125; CC = .125 / sqrt(.25 * .125) = 1/sqrt(2).
  EXPECT_NEAR(*correlation_coefficient(q, p).value, 1 / std::sqrt(2.0), 1e-14);
}

TEST_F(TwoByTwo, Similarity) {
  // min-max: Q' = [1 0; 0 1] / 2, P' = [.5 .5; 0 1] / 2 = [.25 .25; 0 .5]; sum of minima = .25 + .5.
  EXPECT_NEAR(*similarity(q, p).value, 0.75, 1e-15);
}

TEST_F(TwoByTwo, NormalizedScanpathSaliency) {
  // P = [1 1 0 2]: mean 1, deviations [0 0 -1 1], std (N-1) = sqrt(2/3); z at (0,0) = 0, at (1,1) =
  // 1/sqrt(2/3) = sqrt(1.5); NSS = sqrt(1.5) / 2.
  ASSERT_EQ(fix.pixels, (std::vector<int>{0, 3}));
  EXPECT_NEAR(*normalized_scanpath_saliency(p, q.size(), fix).value, std::sqrt(1.5) / 2, 1e-14);
}

TEST_F(TwoByTwo, AucJudd) {
  // Fixated values 1 (pixel 0) and 2 (pixel 3); Nf = 2, N = 4. Threshold 2: 1 pixel >= 2, tp = 1/2,
  // fp = (1-1)/2 = 0. Threshold 1: 3 pixels >= 1, tp = 1, fp = (3-2)/2 = .5.
  // ROC (0,0) (0,.5) (.5,1) (1,1): area = 0 + .5 * 1.5/2 + .5 * 1 = .875.
  EXPECT_NEAR(*auc_judd(p, q.size(), fix).value, 0.875, 1e-15);
}

// P = [0 4; 4 8] (2x2) resized to Q's 3x3: source x of destination column d is (d + .5) * 2/3 - .5 =
// -1/6, .5, 7/6 -> column 0, the mean of 0 and 1, column 1. So P becomes
//   [0 2 4; 2 4 6; 4 6 8] (sum 36), and Q = one-hot at the centre.
struct ThreeByThreeFromTwoByTwo : ::testing::Test {
  cv::Mat q = cv::Mat::zeros(3, 3, CV_64F), p = m2(0, 4, 4, 8);
  void SetUp() override { q.at<double>(1, 1) = 1; }
};

TEST_F(ThreeByThreeFromTwoByTwo, ResizeIsBilinearWithHalfPixelCentres) {
  cv::Mat out;
  resize_bilinear(p, out, 3, 3);
  cv::Mat want = (cv::Mat_<double>(3, 3) << 0, 2, 4, 2, 4, 6, 4, 6, 8);
  EXPECT_LT(cv::norm(out, want, cv::NORM_INF), 1e-14);  // (1.5 * 2/3 - .5) is .5 only to rounding
}

TEST_F(ThreeByThreeFromTwoByTwo, Metrics) {
  // KL = 1 * log(1 / (4/36)) = log 9.
  EXPECT_NEAR(*kl_divergence(q, p).value, std::log(9.0), 1e-14);
  // cov = sum (Q - 1/9)(P - 4) = (8/9)*0 - (1/9) * (32 - 8*4) = 0: uncorrelated, and no warning.
  MetricResult cc = correlation_coefficient(q, p);
  EXPECT_NEAR(*cc.value, 0.0, 1e-15);
  EXPECT_TRUE(cc.warnings.empty());
  // P' = [0 .25 .5; .25 .5 .75; .5 .75 1] / 4.5: its centre is 1/9, Q' is one-hot: SIM = 1/9.
  EXPECT_NEAR(*similarity(q, p).value, 1.0 / 9, 1e-15);
  // Fixations at the centre (value 4) and at x = y = 1, which the clamp puts in pixel (2,2) (value 8).
  // P: mean 4, deviations [-4 -2 0 -2 0 2 0 2 4], ss = 48, std = sqrt(48/8) = sqrt(6).
  // NSS = (0 + 4/sqrt 6) / 2 = 2/sqrt(6).
  FixationMap fix = fixation_map(std::vector<NormalisedPoint>{{0.5, 0.5}, {1.0, 1.0}}, 3, 3);
  ASSERT_EQ(fix.pixels, (std::vector<int>{4, 8}));
  EXPECT_NEAR(*normalized_scanpath_saliency(p, q.size(), fix).value, 2 / std::sqrt(6.0), 1e-14);
  // AUC: threshold 8: 1 pixel, tp .5, fp 0; threshold 4: 6 pixels >= 4, tp 1, fp (6-2)/7 = 4/7.
  // Area = (4/7)(.5 + 1)/2 + (3/7)(1 + 1)/2 = 3/7 + 3/7 = 6/7.
  EXPECT_NEAR(*auc_judd(p, q.size(), fix).value, 6.0 / 7, 1e-15);
}

TEST(SaliencyEdgeCases, IdenticalMaps) {
  cv::Mat a = (cv::Mat_<float>(3, 3) << 1, 2, 3, 4, 5, 6, 7, 8, 9);
  // Each term is Q log(eps + Q/(Q + eps)) ~ -eps: KL is 0 to within N * eps.
  EXPECT_NEAR(*kl_divergence(a, a).value, 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(*correlation_coefficient(a, a).value, 1.0);
  EXPECT_NEAR(*similarity(a, a).value, 1.0, 1e-15);
}

TEST(SaliencyEdgeCases, DisjointMaps) {
  // Q = [1 0; 0 0], P = [0 0; 0 1]: KL = log(eps + 1/eps); CC: deviations [.75 -.25 -.25 -.25] and
  // [-.25 -.25 -.25 .75], cov = -.25, ss = .75 each: CC = -1/3; no mass in common: SIM = 0.
  cv::Mat q = m2(1, 0, 0, 0), p = m2(0, 0, 0, 1);
  EXPECT_NEAR(*kl_divergence(q, p).value, std::log(saliency_eps + 1 / saliency_eps), 1e-12);
  EXPECT_NEAR(*correlation_coefficient(q, p).value, -1.0 / 3, 1e-15);
  EXPECT_EQ(*similarity(q, p).value, 0.0);
}

TEST(SaliencyEdgeCases, EmptyEstimatedMap) {
  // P stays zero (sum 0): KL = 2 * .5 log(eps + .5/eps) = log(eps + .5/eps); CC, NSS, AUC as constant.
  cv::Mat q = m2(1, 0, 0, 1), p = cv::Mat::zeros(2, 2, CV_64F);
  MetricResult kl = kl_divergence(q, p);
  EXPECT_NEAR(*kl.value, std::log(saliency_eps + 0.5 / saliency_eps), 1e-12);
  EXPECT_TRUE(has_issue(kl, SaliencyIssue::empty_map));
  MetricResult cc = correlation_coefficient(q, p);
  EXPECT_EQ(*cc.value, 0.0);
  EXPECT_TRUE(has_issue(cc, SaliencyIssue::empty_map));
  EXPECT_NE(cc.warnings[0].message.find("estimated map is empty"), std::string::npos) << cc.warnings[0].message;
  EXPECT_EQ(*similarity(q, p).value, 0.0);
  FixationMap fix = fixation_map(std::vector<NormalisedPoint>{{0.1, 0.1}}, 2, 2);
  EXPECT_EQ(*normalized_scanpath_saliency(p, q.size(), fix).value, 0.0);
  EXPECT_EQ(*auc_judd(p, q.size(), fix).value, 0.5);
}

TEST(SaliencyEdgeCases, EmptyRealMap) {
  // Q stays zero: every KL term is 0 * log(...) = 0.
  cv::Mat q = cv::Mat::zeros(2, 2, CV_64F), p = m2(1, 2, 3, 4);
  MetricResult kl = kl_divergence(q, p);
  EXPECT_EQ(*kl.value, 0.0);
  EXPECT_TRUE(has_issue(kl, SaliencyIssue::empty_map));
  EXPECT_EQ(*correlation_coefficient(q, p).value, 0.0);
  EXPECT_EQ(*similarity(q, p).value, 0.0);
}

TEST(SaliencyEdgeCases, ConstantEstimatedMap) {
  // P = 3 everywhere sums to the uniform distribution: KL(Q || uniform) = 2 * .5 log(.5/.25) = log 2.
  // SIM: P taken as uniform .25, min with Q' = [.5 0; 0 .5] gives .25 + .25.
  cv::Mat q = m2(1, 0, 0, 1), p = m2(3, 3, 3, 3);
  MetricResult kl = kl_divergence(q, p);
  EXPECT_NEAR(*kl.value, std::log(2.0), 1e-14);
  EXPECT_TRUE(kl.warnings.empty());
  MetricResult cc = correlation_coefficient(q, p), sim = similarity(q, p);
  EXPECT_EQ(*cc.value, 0.0);
  EXPECT_TRUE(has_issue(cc, SaliencyIssue::constant_map));
  EXPECT_NEAR(*sim.value, 0.5, 1e-15);
  EXPECT_TRUE(has_issue(sim, SaliencyIssue::constant_map));
  FixationMap fix = fixation_map(std::vector<NormalisedPoint>{{0.1, 0.1}}, 2, 2);
  MetricResult nss = normalized_scanpath_saliency(p, q.size(), fix), auc = auc_judd(p, q.size(), fix);
  EXPECT_EQ(*nss.value, 0.0);
  EXPECT_TRUE(has_issue(nss, SaliencyIssue::constant_map));
  EXPECT_EQ(*auc.value, 0.5);
  EXPECT_TRUE(has_issue(auc, SaliencyIssue::constant_map));
}

TEST(SaliencyEdgeCases, FixationsMissingOutsideOrEverywhere) {
  cv::Mat p = m2(1, 2, 3, 4);
  FixationMap none = fixation_map(std::vector<NormalisedPoint>{}, 2, 2);
  EXPECT_FALSE(normalized_scanpath_saliency(p, p.size(), none).value);
  EXPECT_TRUE(has_issue(auc_judd(p, p.size(), none), SaliencyIssue::no_fixations));
  FixationMap outside = fixation_map(std::vector<NormalisedPoint>{{-0.1, 0.5}, {0.9, 0.9}, {0.5, 1.5}}, 2, 2);
  EXPECT_EQ(outside.outside, 2);
  ASSERT_EQ(outside.pixels, std::vector<int>{3});
  MetricResult nss = normalized_scanpath_saliency(p, p.size(), outside);
  ASSERT_TRUE(nss.value);
  EXPECT_TRUE(has_issue(nss, SaliencyIssue::fixations_outside));
  FixationMap all = fixation_map(std::vector<NormalisedPoint>{{0, 0}, {1, 0}, {0, 1}, {1, 1}}, 2, 2);
  MetricResult auc = auc_judd(p, p.size(), all);
  EXPECT_FALSE(auc.value);
  EXPECT_TRUE(has_issue(auc, SaliencyIssue::every_pixel_fixated));
  // All metrics in one call: without fixations NSS and AUC-Judd are not available.
  SaliencyScores s = saliency_scores(p, p, nullptr);
  EXPECT_TRUE(s.kl.value && s.cc.value && s.sim.value);
  EXPECT_FALSE(s.nss.value);
  EXPECT_FALSE(s.auc_judd.value);
}

TEST(SaliencyFixations, RoundingRuleAndDuplicates) {
  // Width 4: x in [0, .25) -> column 0, [.25, .5) -> 1, ..., x = 1 -> column 3 (clamped).
  FixationMap f = fixation_map(
      std::vector<NormalisedPoint>{{0.0, 0.0}, {0.2499, 0.0}, {0.25, 0.0}, {1.0, 0.0}, {0.5, 0.99}, {0.51, 0.999}}, 4,
      2);
  EXPECT_EQ(f.points, 6);
  EXPECT_EQ(f.outside, 0);
  EXPECT_EQ(f.pixels, (std::vector<int>{0, 1, 3, 6}));  // (0,0) twice, (0,1), (0,3), (1,2) twice
  std::vector<GazePoint> g = {{0.875f, 0.125f, 0.0}};   // exact in binary: column 7, row 1 of 8x8
  EXPECT_EQ(fixation_map(g, 8, 8).pixels, std::vector<int>{15});
  EXPECT_THROW(fixation_map(std::vector<NormalisedPoint>{{NAN, 0.5}}, 4, 4), InputError);
}

TEST(SaliencyResize, MatchesOpenCvInterLinear) {
  // The double resize follows cv::resize INTER_LINEAR (float) to float precision, up and down.
  cv::RNG rng(7);
  cv::Mat src(13, 27, CV_32F);
  rng.fill(src, cv::RNG::UNIFORM, 0.0, 1.0);
  for (cv::Size to : {cv::Size(64, 32), cv::Size(10, 6), cv::Size(27, 5), cv::Size(1, 1)}) {
    cv::Mat mine, theirs, theirs64;
    resize_bilinear(src, mine, to.width, to.height);
    cv::resize(src, theirs, to, 0, 0, cv::INTER_LINEAR);
    theirs.convertTo(theirs64, CV_64F);
    EXPECT_LT(cv::norm(mine, theirs64, cv::NORM_INF), 1e-5) << to;
  }
}

TEST(SaliencyResize, SizesDifferThenEstimatedFollowsReal) {
  // A smaller estimated map of the same picture is compared at the real map's size.
  cv::Mat big = center_blob(64, 32), small = center_blob(16, 8);
  SaliencyMap q(big, "real map"), p(small, "estimated map", q.size());
  EXPECT_EQ(p.size(), cv::Size(64, 32));
  EXPECT_GT(*correlation_coefficient(q, p).value, 0.99);
}

TEST(SaliencyInput, RefusesNaNInfNegativeAndShapes) {
  cv::Mat q = m2(1, 0, 0, 1);
  cv::Mat nan_map = m2(1, 0, NAN, 1);
  try {
    kl_divergence(q, nan_map);
    FAIL() << "NaN accepted";
  } catch (const InputError& e) {
    const std::string msg = e.problems().str();
    EXPECT_NE(msg.find("estimated map"), std::string::npos) << msg;
    EXPECT_NE(msg.find("NaN at row 1, column 0"), std::string::npos) << msg;
  }
  EXPECT_THROW(correlation_coefficient(m2(1, INFINITY, 0, 0), q), InputError);
  EXPECT_THROW(similarity(q, m2(1, -0.5, 0, 0)), InputError);
  EXPECT_THROW(kl_divergence(cv::Mat(), q), InputError);
  EXPECT_THROW(kl_divergence(q, cv::Mat(2, 2, CV_8UC3, cv::Scalar(1, 2, 3))), InputError);
  // Prepared maps of different sizes are a programmer error.
  SaliencyMap a(q, "real map"), b(cv::Mat::ones(3, 3, CV_64F), "estimated map");
  EXPECT_THROW(kl_divergence(a, b), std::invalid_argument);
}

TEST(SaliencyInput, DepthsGiveTheSameValues) {
  // 8-bit, 16-bit and float versions of one map: the metrics are scale invariant.
  cv::Mat q8 = (cv::Mat_<uint8_t>(2, 3) << 0, 10, 200, 30, 255, 1);
  cv::Mat q16, qf;
  q8.convertTo(q16, CV_16U, 257);
  q8.convertTo(qf, CV_32F, 1 / 255.0);
  cv::Mat p = (cv::Mat_<float>(2, 3) << 0.1f, 0.2f, 0.3f, 0.0f, 0.9f, 0.5f);
  const double kl = *kl_divergence(q8, p).value, cc = *correlation_coefficient(q8, p).value;
  EXPECT_NEAR(*kl_divergence(q16, p).value, kl, 1e-14);
  EXPECT_NEAR(*kl_divergence(qf, p).value, kl, 1e-6);  // qf holds float-rounded values
  EXPECT_NEAR(*correlation_coefficient(q16, p).value, cc, 1e-14);
}

TEST(SaliencyMapBuffer, ReassignReusesTheBuffer) {
  SaliencyMap m(center_blob(64, 32), "real map");
  const double* before = m.data();
  m.assign(center_blob(64, 32, 0.2), "real map");
  EXPECT_EQ(m.data(), before);
  EXPECT_NEAR(cv::sum(m.mat())[0], 1.0, 1e-12);
}

}  // namespace
