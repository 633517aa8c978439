#include "core/import/import_report.hpp"

namespace gd {

void ReasonTally::add(const std::string& reason, long line) {
  for (auto& item : items_) {
    if (item.reason != reason) continue;
    ++item.count;
    if (item.first_lines.size() < kLinesKept) item.first_lines.push_back(line);
    return;
  }
  items_.push_back({reason, 1, {line}});
}

long ReasonTally::total() const {
  long n = 0;
  for (const auto& item : items_) n += item.count;
  return n;
}

long ReasonTally::count(const std::string& reason) const {
  for (const auto& item : items_)
    if (item.reason == reason) return item.count;
  return 0;
}

nlohmann::json to_json(const ReasonTally& t) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& item : t.items())
    a.push_back({{"reason", item.reason}, {"count", item.count}, {"first_lines", item.first_lines}});
  return a;
}

nlohmann::json to_json(const ImportReport& r) {
  nlohmann::json j = {{"ok", true},
                      {"importer", r.importer},
                      {"input", r.input},
                      {"drive", r.drive},
                      {"rows_read", r.rows_read},
                      {"rows_rejected", r.rejected.total()},
                      {"rejected", to_json(r.rejected)},
                      {"written", r.written},
                      {"rate_hz", r.rate_hz},
                      {"median_interval_s", r.median_interval_s},
                      {"drive_rate_hz", r.drive_rate_hz},
                      {"conversions", r.conversions},
                      {"notes", r.notes}};
  if (r.importer != "udacity" && r.importer != "video") {
    j["valid"] = r.valid;
    j["invalid"] = to_json(r.invalid);
    j["alignment"] = r.alignment;
    j["pairing"] = r.pairing;
  }
  if (r.overlap) {
    const TimeOverlap& o = *r.overlap;
    j["overlap"] = {
        {"gaze_start_s", o.gaze_start},       {"gaze_end_s", o.gaze_end},     {"drive_start_s", o.drive_start},
        {"drive_end_s", o.drive_end},         {"overlap_s", o.overlap_s},     {"drive_fraction", o.drive_fraction},
        {"frames_covered", o.frames_covered}, {"frame_count", o.frame_count}, {"window_s", o.window_s}};
  }
  if (r.frames_written > 0) j["frames_written"] = r.frames_written;
  if (r.resampled) {
    const ResampleCounts& c = *r.resampled;
    j["resampled"] = {{"matched", c.matched},
                      {"interpolated", c.interpolated},
                      {"not_covered", c.held},
                      {"rows_unused", c.rows_unused},
                      {"max_gap_s", c.max_gap_s}};
  }
  return j;
}

}  // namespace gd
