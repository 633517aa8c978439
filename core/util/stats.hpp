// Summaries of repeated measurements (an experiment over several seeds): mean, sample standard
// deviation and range, and the per-seed relative change between two methods measured on the same
// seeds, so that a report can say how large a difference is against its spread.
#pragma once
#include <span>
#include <vector>

namespace gd {

struct Spread {
  int n = 0;
  double mean = 0, sd = 0, min = 0, max = 0;  // NaN when n == 0; sd is NaN when n < 2 (n - 1 divisor)
};

// The median of the steps between consecutive times (0 for fewer than two): a recording's nominal
// interval, which pauses do not move as they move the mean.
double median_step(std::span<const double> times);

// Non-finite values are left out (a run that produced no figure), and counted out of n.
Spread spread(std::span<const double> values);

// 100 * (b[i] - a[i]) / a[i] for each pair where both are finite and a[i] != 0: the relative change
// of b against a in percent, per seed.
std::vector<double> paired_percent_change(std::span<const double> a, std::span<const double> b);

}  // namespace gd
