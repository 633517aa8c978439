// log_positive_normal against std::log over its whole domain (every binade of normal doubles, and densely
// around 1 where log is small), within 2 ulp relative.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <random>

#include "core/util/fast_log.hpp"

namespace {

TEST(FastLog, MatchesStdLogOverTheNormalRange) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(1.0, 2.0);
  double worst = 0;
  auto check = [&](double x) {
    const double want = std::log(x), got = gd::log_positive_normal(x);
    const double err = want == 0 ? std::abs(got) : std::abs(got - want) / std::abs(want);
    worst = std::max(worst, err);
  };
  for (int e = -1022; e <= 1023; ++e)
    for (int i = 0; i < 64; ++i) check(std::ldexp(u(rng), e));
  std::uniform_real_distribution<double> near1(0.7, 1.42);
  for (int i = 0; i < 200000; ++i) check(near1(rng));
  for (double x : {DBL_MIN, DBL_MAX, 1.0, 2.0, 0.5, 2.2204e-16, 1 / 2.2204e-16, std::sqrt(0.5), std::sqrt(2.0),
                   std::nextafter(1.0, 0.0), std::nextafter(1.0, 2.0)})
    check(x);
  EXPECT_LT(worst, 2 * DBL_EPSILON) << "worst relative error " << worst;
  EXPECT_EQ(gd::log_positive_normal(1.0), 0.0);
}

}  // namespace
