#include "core/sim/road.hpp"

#include <algorithm>
#include <cmath>

namespace gd::sim {

int Lanes::nearest(double lateral) {
  const int lane = static_cast<int>(std::lround(lateral / width)) + 1;
  return std::clamp(lane, 0, count - 1);
}

Road::Road(const std::vector<CurvatureSegment>& profile, double lead_in) {
  s0_ = -std::ceil(lead_in);
  // Curvature at every sample: 0 on the lead-in, the profile's linear pieces after s = 0.
  std::vector<double> k;
  const long lead = static_cast<long>(-s0_);
  k.assign(static_cast<std::size_t>(lead), 0.0);
  double total = 0;
  for (const auto& seg : profile) total += seg.length;
  const long n = lead + static_cast<long>(std::ceil(total)) + 2;
  k.resize(static_cast<std::size_t>(n), 0.0);
  double seg_start = 0;
  std::size_t si = 0;
  for (long i = lead; i < n; ++i) {
    const double s = static_cast<double>(i - lead);
    // A boundary sample takes the earlier segment's end value (continuous profiles agree on it).
    while (si < profile.size() && s > seg_start + profile[si].length) seg_start += profile[si++].length;
    if (si < profile.size()) {
      const auto& seg = profile[si];
      const double f = seg.length > 0 ? (s - seg_start) / seg.length : 0;
      k[static_cast<std::size_t>(i)] = seg.k0 + (seg.k1 - seg.k0) * f;
    }
  }
  // Integrate heading and position: heading is the integral of curvature; positions by Simpson's
  // rule on cos/sin of the (quadratic-in-s) heading within each metre.
  x_.assign(k.size(), 0.0);
  y_.assign(k.size(), 0.0);
  heading_.assign(k.size(), 0.0);
  curvature_ = k;
  x_[0] = s0_;
  for (std::size_t i = 1; i < k.size(); ++i) {
    const double ka = k[i - 1], kb = k[i];
    const double h0 = heading_[i - 1];
    const double hm = h0 + step_ * (0.375 * ka + 0.125 * kb);  // heading at mid-step, curvature linear
    const double h1 = h0 + step_ * 0.5 * (ka + kb);
    heading_[i] = h1;
    x_[i] = x_[i - 1] + step_ / 6.0 * (std::cos(h0) + 4 * std::cos(hm) + std::cos(h1));
    y_[i] = y_[i - 1] + step_ / 6.0 * (std::sin(h0) + 4 * std::sin(hm) + std::sin(h1));
  }
}

void Road::index(double s, long& i, double& f) const {
  const double u = std::clamp((s - s0_) / step_, 0.0, static_cast<double>(x_.size() - 1));
  i = std::min(static_cast<long>(u), static_cast<long>(x_.size()) - 2);
  f = u - static_cast<double>(i);
}

Pose2 Road::pose(double s) const {
  long i;
  double f;
  index(s, i, f);
  const auto a = static_cast<std::size_t>(i), b = a + 1;
  Pose2 p;
  p.x = x_[a] + f * (x_[b] - x_[a]);
  p.y = y_[a] + f * (y_[b] - y_[a]);
  p.heading = heading_[a] + f * (heading_[b] - heading_[a]);
  // Beyond the sampled range, continue straight.
  const double lo = s0_, hi = length();
  if (s > hi) {
    p.x += (s - hi) * std::cos(p.heading);
    p.y += (s - hi) * std::sin(p.heading);
  } else if (s < lo) {
    p.x -= (lo - s) * std::cos(p.heading);
    p.y -= (lo - s) * std::sin(p.heading);
  }
  return p;
}

double Road::curvature(double s) const {
  if (s < s0_ || s > length()) return 0;
  long i;
  double f;
  index(s, i, f);
  const auto a = static_cast<std::size_t>(i);
  return curvature_[a] + f * (curvature_[a + 1] - curvature_[a]);
}

void Road::point(double s, double lateral, double& x, double& y) const {
  const Pose2 p = pose(s);
  x = p.x - lateral * std::sin(p.heading);
  y = p.y + lateral * std::cos(p.heading);
}

Road::Frenet Road::project(double x, double y, double s_hint) const {
  double s = s_hint;
  for (int it = 0; it < 12; ++it) {
    const Pose2 p = pose(s);
    const double dx = x - p.x, dy = y - p.y;
    const double c = std::cos(p.heading), sn = std::sin(p.heading);
    const double along = dx * c + dy * sn;
    const double lateral = -dx * sn + dy * c;
    // Newton on the foot point: the along-track residual scales with 1 - k * lateral.
    const double denom = std::max(0.2, 1.0 - curvature(s) * lateral);
    s += along / denom;
    if (std::fabs(along) < 1e-7) break;
  }
  const Pose2 p = pose(s);
  const double dx = x - p.x, dy = y - p.y;
  return {s, -dx * std::sin(p.heading) + dy * std::cos(p.heading)};
}

}  // namespace gd::sim
