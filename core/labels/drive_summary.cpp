#include "core/labels/drive_summary.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace gd {

DriveSummary summarize(const Drive& d, const Segments& segments, double window) {
  DriveSummary s;
  s.frames = d.frame_count();
  s.fps = d.meta().fps;
  s.duration_s = d.duration();
  const auto& rows = d.frames();
  if (!rows.empty()) {
    s.steering_min = s.steering_max = rows[0].steering;
    s.speed_min = s.speed_max = rows[0].speed;
  }
  for (const auto& r : rows) {
    s.steering_min = std::min(s.steering_min, r.steering);
    s.steering_max = std::max(s.steering_max, r.steering);
    s.steering_mean_abs += std::abs(r.steering);
    s.speed_min = std::min(s.speed_min, r.speed);
    s.speed_max = std::max(s.speed_max, r.speed);
    s.recovery_frames += r.recovery;
  }
  if (!rows.empty()) s.steering_mean_abs /= static_cast<double>(rows.size());

  const auto& g = d.gaze();
  s.gaze_samples = static_cast<long>(g.size());
  for (const auto& x : g) s.gaze_valid += x.valid;
  if (g.size() >= 2 && g.back().t > g.front().t)
    s.gaze_rate_hz = static_cast<double>(g.size() - 1) / (g.back().t - g.front().t);
  // Frames with a valid sample in [t - window, t]: two pointers over both sorted sequences.
  long covered = 0;
  std::size_t lo = 0, last_valid = 0;
  bool have_valid = false;
  for (const auto& r : rows) {
    while (lo < g.size() && g[lo].t <= r.t) {
      if (g[lo].valid) {
        last_valid = lo;
        have_valid = true;
      }
      ++lo;
    }
    if (have_valid && g[last_valid].t >= r.t - window) ++covered;
  }
  s.recorded_gaze_maps = static_cast<long>(d.recorded_gaze_map_count());
  if (s.frames > 0)
    s.gaze_coverage = static_cast<double>(std::max(covered, s.recorded_gaze_maps)) / static_cast<double>(s.frames);

  for (const auto& seg : segments) {
    if (seg.kind == SegmentKind::overtake) {
      ++s.overtake_segments;
      s.overtake_frames += seg.length();
    } else {
      ++s.exclude_segments;
      s.exclude_frames += seg.length();
    }
  }
  return s;
}

nlohmann::json to_json(const DriveSummary& s) {
  return {{"frames", s.frames},
          {"duration_s", s.duration_s},
          {"fps", s.fps},
          {"steering_deg", {{"min", s.steering_min}, {"max", s.steering_max}, {"mean_abs", s.steering_mean_abs}}},
          {"speed_mps", {{"min", s.speed_min}, {"max", s.speed_max}}},
          {"recovery_frames", s.recovery_frames},
          {"gaze",
           {{"samples", s.gaze_samples},
            {"valid", s.gaze_valid},
            {"rate_hz", s.gaze_rate_hz},
            {"coverage", s.gaze_coverage},
            {"recorded_maps", s.recorded_gaze_maps}}},
          {"segments",
           {{"overtake", {{"count", s.overtake_segments}, {"frames", s.overtake_frames}}},
            {"exclude", {{"count", s.exclude_segments}, {"frames", s.exclude_frames}}}}}};
}

}  // namespace gd
