#include "core/import/gaze_align.hpp"

#include <algorithm>
#include <cmath>

#include "core/util/format.hpp"

namespace gd {

const char* AlignResult::confidence() const {
  // A few seconds of steering correlate with almost any gaze at some offset: 30 s at least.
  return correlation >= 0.3 && correlation - runner_up >= 0.1 && lobe_s <= 6 && overlap_s >= 30 ? "high" : "low";
}

namespace {

// The horizontal gaze on a uniform grid of the gaze clock (from its first sample, `hz` per s):
// linear between valid samples no more than 0.1 s apart, NaN elsewhere.
std::vector<double> gaze_x_grid(const RawGaze& gaze, double hz, double& t_first) {
  std::vector<std::pair<double, double>> pts;
  for (const auto& s : gaze.samples)
    if (s.valid && std::isfinite(s.x)) pts.emplace_back(s.t, s.x);
  if (pts.size() < 2) return {};
  t_first = gaze.samples.front().t;
  const double span = pts.back().first - t_first;
  std::vector<double> grid(static_cast<std::size_t>(std::floor(span * hz)) + 1, NAN);
  std::size_t j = 0;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double t = t_first + static_cast<double>(i) / hz;
    while (j + 1 < pts.size() && pts[j + 1].first < t) ++j;
    if (j + 1 >= pts.size()) break;
    const auto [t0, x0] = pts[j];
    const auto [t1, x1] = pts[j + 1];
    if (t < t0 || t1 - t0 > 0.1) continue;
    grid[i] = t1 > t0 ? x0 + (x1 - x0) * (t - t0) / (t1 - t0) : x0;
  }
  return grid;
}

double steering_at(const std::vector<FrameRow>& rows, double t) {
  auto it = std::lower_bound(rows.begin(), rows.end(), t, [](const FrameRow& r, double v) { return r.t < v; });
  if (it == rows.begin()) return rows.front().steering;
  if (it == rows.end()) return rows.back().steering;
  const FrameRow& b = *it;
  const FrameRow& a = *(it - 1);
  return a.steering + (b.steering - a.steering) * (t - a.t) / (b.t - a.t);
}

}  // namespace

AlignResult estimate_gaze_offset(const Drive& drive, const RawGaze& gaze, const AlignOptions& o) {
  const auto& rows = drive.frames();
  if (rows.size() < 2) throw InputError(drive.path().string(), 0, "", "expected a drive of at least 2 frames");
  const double hz = o.grid_hz;
  double t_first = 0;
  const std::vector<double> gx = gaze_x_grid(gaze, hz, t_first);
  if (gx.size() < 10) throw InputError("", 0, "--gaze", "expected valid gaze samples to align, found too few");
  // The steering on the drive's grid.
  const double t_end = rows.back().t;
  std::vector<double> st;
  for (double t = rows.front().t; t <= t_end; t += 1.0 / hz) st.push_back(steering_at(rows, t));
  double mean = 0, var = 0;
  for (double v : st) mean += v;
  mean /= static_cast<double>(st.size());
  for (double v : st) var += (v - mean) * (v - mean);
  if (!(var > 1e-9 * static_cast<double>(st.size())))
    throw InputError(drive.path().string(), 0, "steering",
                     "expected steering that varies (bends) to align the gaze by, found a constant");

  AlignResult best;
  best.correlation = -2;
  const long n_offsets = static_cast<long>(std::floor(2 * o.max_offset_s / o.step_s)) + 1;
  for (long k = 0; k < n_offsets; ++k) {
    const double offset = -o.max_offset_s + static_cast<double>(k) * o.step_s;
    // Drive time tau looks at the gaze of tau - lead, which sits at gaze-clock index (tau - lead - offset) * hz.
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    long n = 0;
    for (std::size_t i = 0; i < st.size(); ++i) {
      const double tau = rows.front().t + static_cast<double>(i) / hz;
      const double g = (tau - o.lead_s - offset) * hz;
      if (g < 0) continue;
      const auto gi = static_cast<std::size_t>(std::lround(g));
      if (gi >= gx.size() || std::isnan(gx[gi])) continue;
      const double x = gx[gi], y = st[i];
      sx += x;
      sy += y;
      sxx += x * x;
      syy += y * y;
      sxy += x * y;
      ++n;
    }
    double r = NAN;
    // At least a third of the drive must overlap the gaze, or a short overlap can win by chance.
    if (n >= std::max<long>(20, static_cast<long>(st.size()) / 3)) {
      const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
      if (vx > 0 && vy > 0) r = cov / std::sqrt(vx * vy);
    }
    best.curve.emplace_back(offset, r);
    if (std::isfinite(r) && r > best.correlation) {
      best.correlation = r;
      best.offset_s = offset;
      best.points = n;
      best.overlap_s = static_cast<double>(n) / hz;
    }
  }
  if (best.correlation < -1)
    throw InputError("", 0, "--gaze",
                     "expected the gaze and the drive to overlap by a third of the drive at some offset within +-" +
                         shortest(o.max_offset_s) + " s (--max-offset), found no such offset");
  // The peak's lobe: the offsets around it within 0.1 of its r. The runner-up is the best r outside
  // it, so a broad peak's own shoulders never count as a rival.
  std::size_t peak = 0;
  for (std::size_t k = 0; k < best.curve.size(); ++k)
    if (best.curve[k].first == best.offset_s) peak = k;
  auto in_lobe = [&](std::size_t k) {
    return std::isfinite(best.curve[k].second) && best.curve[k].second >= best.correlation - 0.1;
  };
  std::size_t lo = peak, hi = peak;
  while (lo > 0 && in_lobe(lo - 1)) --lo;
  while (hi + 1 < best.curve.size() && in_lobe(hi + 1)) ++hi;
  best.lobe_s = best.curve[hi].first - best.curve[lo].first;
  // Another peak: a local maximum outside the lobe (the lobe's falling sides are not one).
  best.runner_up = -1;
  auto r_at = [&](std::size_t k) { return best.curve[k].second; };
  for (std::size_t k = 1; k + 1 < best.curve.size(); ++k) {
    const double r = r_at(k);
    if ((k >= lo && k <= hi) || !std::isfinite(r) || !(r >= r_at(k - 1)) || !(r >= r_at(k + 1))) continue;
    if (r > best.runner_up) {
      best.runner_up = r;
      best.runner_up_offset_s = best.curve[k].first;
    }
  }
  return best;
}

}  // namespace gd
