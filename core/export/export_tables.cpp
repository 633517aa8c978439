#include "core/export/export_tables.hpp"

#include <cmath>

#include "core/util/format.hpp"

namespace gd {

// Model outputs and metrics are float precision: print them as floats (0.0245, not 0.024477526545524597).
static std::string cell(double v) { return std::isfinite(v) ? shortest(static_cast<float>(v)) : ""; }

std::string frames_table_csv(const std::vector<FrameTableRow>& rows, const Segments& segments) {
  std::string s = "frame,t,steering,predicted,mc_mean,mc_var,kl,cc,segment\n";
  for (const auto& r : rows) {
    bool ot = in_segment(segments, r.frame, SegmentKind::overtake),
         ex = in_segment(segments, r.frame, SegmentKind::exclude);
    s += std::to_string(r.frame) + "," + shortest(r.t) + "," + shortest(r.steering) + "," + cell(r.predicted) + "," +
         cell(r.mc_mean) + "," + cell(r.mc_var) + "," + cell(r.kl) + "," + cell(r.cc) + "," +
         (ot && ex ? "overtake+exclude"
          : ot     ? "overtake"
          : ex     ? "exclude"
                   : "") +
         "\n";
  }
  return s;
}

std::string annotations_csv(const Segments& segments, const std::vector<double>& t, double fps) {
  std::string s = "index,timestamp,label,duration\n";
  const long n = static_cast<long>(t.size());
  for (const auto& seg : segments) {
    if (seg.start >= n) continue;
    double start = t[static_cast<std::size_t>(seg.start)];
    double end = seg.end < n ? t[static_cast<std::size_t>(seg.end)] : t.back() + (fps > 0 ? 1.0 / fps : 0.0);
    double duration = std::round((end - start) * 1e6) / 1e6;  // microseconds: no 0.30000000000000027
    s +=
        std::to_string(seg.start) + "," + shortest(start) + "," + to_string(seg.kind) + "," + shortest(duration) + "\n";
  }
  return s;
}

}  // namespace gd
