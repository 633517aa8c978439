// Pupil Player's fixations.csv and blinks.csv (docs/importers.md). A fixation's point is repeated
// every 20 ms or less from its start to its end, as for Tobii fixation files; a blink makes the
// gaze samples from its start to its end invalid.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

RawGaze read_pupil_fixations(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected_header =
      "a Pupil fixations.csv header with start_timestamp, duration, norm_pos_x, norm_pos_y";
  TableReader in(path);
  start_table(in, expected_header);
  const Header header(in.row());
  const int c_start = find_column(header.views, {"start_timestamp"}), c_dur = find_column(header.views, {"duration"}),
            c_x = find_column(header.views, {"norm_pos_x"}), c_y = find_column(header.views, {"norm_pos_y"}),
            c_conf = find_column(header.views, {"confidence"}),
            c_index = find_column(header.views, {"start_frame_index"});
  const std::string missing =
      missing_columns({{c_start, "start_timestamp"}, {c_dur, "duration"}, {c_x, "norm_pos_x"}, {c_y, "norm_pos_y"}});
  if (!missing.empty()) refuse_header(path, header.line, expected_header, header.views, ',', missing, "pupil");
  RawGaze raw;
  raw.device = "Pupil Labs (Pupil Player fixations)";
  raw.time_column = "start_timestamp";
  if (c_index >= 0) raw.index_column = "start_frame_index";
  const std::size_t needed = static_cast<std::size_t>(std::max({c_start, c_dur, c_x, c_y, c_conf, c_index})) + 1;
  const std::string below = "confidence below " + shortest(o.min_confidence);
  long fixations = 0;
  DataRows rows(in, {.count = needed}, report);
  while (rows.next()) {
    if (!rows.fits()) continue;
    auto start = rows.finite_number(c_start, "start_timestamp", "a time in s");
    auto dur = rows.finite_number(c_dur, "duration", "a duration in ms");
    if (!start || !dur) continue;
    if (*dur < 0) {
      rows.error("duration", "expected a duration >= 0 ms, found " + shortest(*dur));
      continue;
    }
    double x = NAN, y = NAN;
    if (!rows.position(c_x, c_y, "norm_pos_x", "norm_pos_y", "a number (or empty or NaN when lost)", x, y)) continue;
    std::optional<double> conf = 1.0;
    if (c_conf >= 0) conf = rows.finite_number(c_conf, "confidence", "a confidence in [0,1]");
    if (!conf) continue;
    ++fixations;
    RawGazeSample s;
    s.line = rows.line();
    if (c_index >= 0)
      if (auto i = parse_int(rows.field(c_index)); i && *i >= 0) s.index = static_cast<long>(*i);
    set_pupil_point(x, y, *conf, o.min_confidence, below, s, report);
    const double d_s = *dur / 1000;
    const long steps = s.valid && d_s > 0 ? static_cast<long>(std::ceil(d_s / fixation_sample_step_s - 1e-9)) : 0;
    for (long k = 0; k <= steps; ++k) {
      s.t = *start + (steps > 0 ? d_s * static_cast<double>(k) / static_cast<double>(steps) : 0);
      raw.samples.push_back(s);
    }
  }
  rows.throw_if_errors();
  // Fixations come in start order; a rounding at a shared boundary must not make time go back.
  for (std::size_t i = 1; i < raw.samples.size(); ++i)
    raw.samples[i].t = std::max(raw.samples[i].t, raw.samples[i - 1].t);
  report.conversions.push_back("a Pupil fixations.csv: " + std::to_string(fixations) +
                               " fixations, each at its point from start_timestamp for its duration, a sample every "
                               "20 ms or less");
  report.conversions.push_back(
      "y = 1 - norm_pos_y (Pupil's origin is bottom-left); time: start_timestamp s + "
      "duration ms / 1000");
  return raw;
}

void apply_pupil_blinks(RawGaze& raw, const std::string& blinks_path, ImportReport& report) {
  ImportReport blink_report;
  TableReader in(blinks_path);
  start_table(in, "a Pupil blinks.csv header with start_timestamp, end_timestamp");
  const Header header(in.row());
  const int c_start = find_column(header.views, {"start_timestamp"}),
            c_end = find_column(header.views, {"end_timestamp"});
  if (c_start < 0 || c_end < 0) {
    report.notes.push_back(blinks_path + " has no start_timestamp and end_timestamp columns: not applied");
    return;
  }
  std::vector<std::pair<double, double>> blinks;
  DataRows rows(in, {.count = static_cast<std::size_t>(std::max(c_start, c_end)) + 1}, blink_report);
  while (rows.next()) {
    if (!rows.fits()) continue;
    auto a = rows.finite_number(c_start, "start_timestamp", "a time in s");
    auto b = rows.finite_number(c_end, "end_timestamp", "a time in s");
    if (a && b && *b >= *a) blinks.emplace_back(*a, *b);
  }
  rows.throw_if_errors();
  std::sort(blinks.begin(), blinks.end());
  long marked = 0;
  for (auto& s : raw.samples) {
    auto it =
        std::upper_bound(blinks.begin(), blinks.end(), std::make_pair(s.t, std::numeric_limits<double>::infinity()));
    if (it == blinks.begin() || s.t > (it - 1)->second) continue;
    // Overlapping blinks: an earlier one may still cover t.
    report.invalid.add("in a blink (blinks.csv)", s.line);
    if (s.valid) ++marked;
    s.valid = false;
    s.x = s.y = NAN;
  }
  report.conversions.push_back(blinks_path + ": " + std::to_string(blinks.size()) + " blinks; " +
                               std::to_string(marked) + " samples during them made invalid");
}

}  // namespace gd
