#include <gtest/gtest.h>

#include <cmath>

#include "core/util/stats.hpp"

using namespace gd;

TEST(Stats, SpreadIsMeanSampleSdAndRangeOfTheFiniteValues) {
  const std::vector<double> v = {4, NAN, 1, 3, 2, INFINITY};
  const Spread s = spread(v);
  EXPECT_EQ(s.n, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(5.0 / 3.0));  // sum of squares 5 over n - 1 = 3
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 4);
  const Spread one = spread(std::vector<double>{7});
  EXPECT_EQ(one.mean, 7);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(spread(std::vector<double>{}).mean));
}

TEST(Stats, PairedPercentChangeSkipsIncompletePairs) {
  const std::vector<double> a = {2, 4, NAN, 0, 5}, b = {1, 5, 3, 1, NAN};
  EXPECT_EQ(paired_percent_change(a, b), (std::vector<double>{-50, 25}));
}

namespace {

// Steps 0.1, 0.1, 5.0 (a pause), 0.1: the median is the nominal 0.1; the mean (1.325) is not.
TEST(MedianStep, IsTheNominalIntervalWhateverThePauses) {
  const std::vector<double> t = {0.0, 0.1, 0.2, 5.2, 5.3};
  EXPECT_NEAR(gd::median_step(t), 0.1, 1e-12);
  EXPECT_EQ(gd::median_step(std::vector<double>{3.0}), 0);
  EXPECT_EQ(gd::median_step(std::vector<double>{}), 0);
}

}  // namespace
