#include "core/gaze/fixation_detector.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace gd {

namespace {

double median3(double a, double b, double c) { return std::max(std::min(a, b), std::min(std::max(a, b), c)); }

double median_period(const std::vector<GazeSample>& g) {
  std::vector<double> dt;
  for (std::size_t k = 1; k < g.size(); ++k) dt.push_back(g[k].t - g[k - 1].t);
  if (dt.empty()) return 0;
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

}  // namespace

std::vector<Fixation> detect_fixations(const std::vector<GazeSample>& g, const IvtSettings& s) {
  const std::size_t n = g.size();
  std::vector<Fixation> out;
  if (n < 2) return out;
  // Gaze angles through the pinhole (deg); the median filter works on them.
  const double focal = 0.5 * s.width / std::tan(0.5 * s.hfov_deg * M_PI / 180.0);
  std::vector<double> ax(n, 0), ay(n, 0);
  for (std::size_t k = 0; k < n; ++k)
    if (g[k].valid) {
      ax[k] = std::atan((g[k].x - 0.5) * s.width / focal) * 180.0 / M_PI;
      ay[k] = std::atan((g[k].y - 0.5) * s.height / focal) * 180.0 / M_PI;
    }
  std::vector<double> fx = ax, fy = ay;
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (g[k - 1].valid && g[k].valid && g[k + 1].valid) {
      fx[k] = median3(ax[k - 1], ax[k], ax[k + 1]);
      fy[k] = median3(ay[k - 1], ay[k], ay[k + 1]);
    }
  const auto dir = [&](std::size_t k) {
    const double tx = std::tan(fx[k] * M_PI / 180.0), ty = std::tan(fy[k] * M_PI / 180.0);
    const double norm = std::sqrt(tx * tx + ty * ty + 1);
    return std::array<double, 3>{tx / norm, ty / norm, 1 / norm};
  };
  const double period = median_period(g);
  std::size_t run_start = 0;
  bool in_run = false;
  const auto close = [&](std::size_t last) {
    const double d = g[last].t - g[run_start].t + period;
    if (d >= s.min_fixation_s - 1e-9) out.push_back({g[run_start].t, d});
    in_run = false;
  };
  for (std::size_t k = 1; k < n; ++k) {
    bool slow = false;
    const double dt = g[k].t - g[k - 1].t;
    if (g[k].valid && g[k - 1].valid && dt > 0) {
      const auto a = dir(k - 1), b = dir(k);
      const double c = std::clamp(a[0] * b[0] + a[1] * b[1] + a[2] * b[2], -1.0, 1.0);
      slow = std::acos(c) * 180.0 / M_PI / dt < s.velocity_deg_s;
    }
    if (slow && !in_run) {
      run_start = k;
      in_run = true;
    } else if (!slow && in_run) {
      close(k - 1);
    }
  }
  if (in_run) close(n - 1);
  return out;
}

FixationSummary summarise_fixations(const std::vector<GazeSample>& g, const IvtSettings& s) {
  FixationSummary r;
  if (g.empty()) return r;
  const std::vector<Fixation> f = detect_fixations(g, s);
  r.fixations = static_cast<long>(f.size());
  if (!f.empty()) {
    std::vector<double> d;
    for (const Fixation& x : f) d.push_back(x.duration);
    std::sort(d.begin(), d.end());
    r.median_s = d.size() % 2 ? d[d.size() / 2] : 0.5 * (d[d.size() / 2 - 1] + d[d.size() / 2]);
  }
  const double total = g.back().t - g.front().t + median_period(g);
  r.per_second = total > 0 ? static_cast<double>(f.size()) / total : 0;
  long invalid = 0;
  for (const GazeSample& x : g) invalid += x.valid ? 0 : 1;
  r.invalid_share = static_cast<double>(invalid) / static_cast<double>(g.size());
  // Spread, with the angles the detector uses (no median filter).
  const double focal = 0.5 * s.width / std::tan(0.5 * s.hfov_deg * M_PI / 180.0);
  std::vector<double> ax, ay;
  for (const GazeSample& x : g)
    if (x.valid) {
      ax.push_back(std::atan((x.x - 0.5) * s.width / focal) * 180.0 / M_PI);
      ay.push_back(std::atan((x.y - 0.5) * s.height / focal) * 180.0 / M_PI);
    }
  const auto sd = [](const std::vector<double>& v) {
    double m = 0, q = 0;
    for (double a : v) m += a;
    m /= static_cast<double>(v.size());
    for (double a : v) q += (a - m) * (a - m);
    return std::sqrt(q / static_cast<double>(v.size()));
  };
  if (!ay.empty()) {
    r.x_sd_deg = sd(ax);
    r.y_sd_deg = sd(ay);
    std::sort(ay.begin(), ay.end());
    const auto at = [&](double q) {
      return ay[static_cast<std::size_t>(std::lround(q * static_cast<double>(ay.size() - 1)))];
    };
    r.y_p05_deg = at(0.05);
    r.y_p50_deg = at(0.5);
    r.y_p95_deg = at(0.95);
  }
  return r;
}

}  // namespace gd
