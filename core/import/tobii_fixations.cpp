// Tobii fixation files as EMDAT writes them for its Tobii 4C data (label,x,y,start,end,duration):
// one row per fixation or saccade, times in us on the recording's clock, x and y in percent of the
// display area (origin top-left). Checked against the gaze file of the same recording
// (docs/importers.md): the 4C's gaze is at (0.52, 0.44) during the fixation at (49.4, 43.4).
// A fixation covers its whole duration: its point is repeated every 20 ms or less from its start to
// its end; saccades are not gaze positions and are skipped (counted).
#include <cmath>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

bool is_tobii_fixation_header(std::string_view first_line) {
  return trim(first_line).rfind("label,x,y,start,end", 0) == 0;
}

RawGaze read_tobii_fixation_csv(const std::string& path, ImportReport& report) {
  const std::string expected_header = "a ',' separated header label,x,y,start,end,duration";
  TableReader in(path);
  start_table(in, expected_header);
  const Header header(in.row());
  const int c_label = find_column(header.views, {"label"}), c_x = find_column(header.views, {"x"}),
            c_y = find_column(header.views, {"y"}), c_start = find_column(header.views, {"start"}),
            c_end = find_column(header.views, {"end"});
  const std::string missing =
      missing_columns({{c_label, "label"}, {c_x, "x"}, {c_y, "y"}, {c_start, "start"}, {c_end, "end"}});
  if (!missing.empty()) refuse_header(path, header.line, expected_header, header.views, ',', missing, "tobii");
  RawGaze raw;
  raw.device = "Tobii (fixation file)";
  raw.time_column = "start";
  long fixations = 0;
  DataRows rows(in, {.count = header.names.size()}, report);
  while (rows.next()) {
    if (!rows.fits()) continue;
    const std::string_view label = trim(rows.field(c_label));
    if (label != "fixation") {
      if (label == "saccade")
        report.rejected.add("a saccade (not a gaze position)", rows.line());
      else
        rows.error("label", "expected fixation or saccade, found " + describe_field(label));
      continue;
    }
    auto start = rows.finite_number(c_start, "start", "a time in us");
    auto end = rows.finite_number(c_end, "end", "a time in us");
    if (!start || !end) continue;
    if (*end < *start) {
      rows.error("end", "expected an end at or after the start " + shortest(*start) + ", found " + shortest(*end));
      continue;
    }
    double x = NAN, y = NAN;
    if (!rows.position(c_x, c_y, "x", "y", "a number in percent of the display (or empty when lost)", x, y)) continue;
    ++fixations;
    RawGazeSample s;
    s.line = rows.line();
    const bool inside = std::isfinite(x) && std::isfinite(y) && x >= 0 && x <= 100 && y >= 0 && y <= 100;
    if (inside) {
      s.valid = true;
      s.x = static_cast<float>(x / 100);
      s.y = static_cast<float>(y / 100);
    } else {
      report.invalid.add(std::isfinite(x) && std::isfinite(y) ? "outside the display area" : "position NaN or empty",
                         s.line);
    }
    // In us, where the file's integers are exact: the last sample is the end itself, which is where
    // the next fixation may start (times must not decrease).
    const double d_us = *end - *start;
    const long steps =
        s.valid && d_us > 0 ? static_cast<long>(std::ceil(d_us / (fixation_sample_step_s * 1e6) - 1e-9)) : 0;
    for (long k = 0; k <= steps; ++k) {
      s.t = (steps > 0 ? *start + d_us * static_cast<double>(k) / static_cast<double>(steps) : *start) / 1e6;
      raw.samples.push_back(s);
    }
  }
  rows.throw_if_errors();
  report.conversions.push_back("a fixation file: " + std::to_string(fixations) +
                               " fixations, each at its point from its start to its end, a sample every 20 ms or less");
  report.conversions.push_back("time: start and end us / 1e6 = s");
  report.conversions.push_back("x, y: percent of the display area / 100 (origin top-left)");
  return raw;
}

}  // namespace gd
