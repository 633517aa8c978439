// Tobii Pro SDK-style CSV (the gaze_data dictionaries written by a script, e.g. EMDAT's Tobii 4C
// files): ';'-separated, points as tuples "(x, y)", columns in any order. Time from
// device_time_stamp (us; system_time_stamp is often printed with too few digits to time 90 Hz
// samples). The two eyes' display-area points (origin top-left) are averaged where both are valid;
// one eye is used where only one is. "\r\r\n" line ends are accepted; a truncated last row is skipped.
// Its fixation file (label,x,y,start,end,duration) is read by tobii_fixations.cpp.
#include <cmath>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace {

struct Point {
  double x = NAN, y = NAN;
};

// "(0.13, 0.63)" -> {0.13, 0.63}; "(nan, nan)" -> NaNs; nullopt when not a pair.
std::optional<Point> parse_tuple(std::string_view s) {
  s = trim(s);
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') return std::nullopt;
  s = s.substr(1, s.size() - 2);
  auto comma = s.find(',');
  if (comma == std::string_view::npos || s.find(',', comma + 1) != std::string_view::npos) return std::nullopt;
  auto x = parse_double(s.substr(0, comma)), y = parse_double(s.substr(comma + 1));
  if (!x || !y) return std::nullopt;
  return Point{*x, *y};
}

// 1/0, or True/False as Python prints them.
std::optional<bool> parse_validity(std::string_view s) {
  s = trim(s);
  if (s == "1" || s == "True" || s == "true") return true;
  if (s == "0" || s == "False" || s == "false") return false;
  return std::nullopt;
}

}  // namespace

RawGaze read_tobii_csv_gaze(const std::string& path, const GazeReadOptions&, ImportReport& report) {
  const std::string expected_header =
      "a ';'-separated header with device_time_stamp, left_gaze_point_on_display_area, "
      "right_gaze_point_on_display_area, left_gaze_point_validity, right_gaze_point_validity";
  TableOptions options;
  options.delimiter = ';';
  TableReader in(path, options);
  start_table(in, expected_header);
  const Header header(in.row());
  if (header.views.size() == 1 && is_tobii_fixation_header(header.views[0]))
    return read_tobii_fixation_csv(path, report);
  const int c_time = find_column(header.views, {"device_time_stamp"});
  const int c_lp = find_column(header.views, {"left_gaze_point_on_display_area"});
  const int c_rp = find_column(header.views, {"right_gaze_point_on_display_area"});
  const int c_lv = find_column(header.views, {"left_gaze_point_validity"});
  const int c_rv = find_column(header.views, {"right_gaze_point_validity"});
  const std::string missing =
      missing_columns({{c_time, find_column(header.views, {"system_time_stamp"}) >= 0
                                    ? "device_time_stamp (system_time_stamp is too coarse to time the samples)"
                                    : "device_time_stamp"},
                       {c_lp, "left_gaze_point_on_display_area"},
                       {c_rp, "right_gaze_point_on_display_area"},
                       {c_lv, "left_gaze_point_validity"},
                       {c_rv, "right_gaze_point_validity"}});
  if (!missing.empty()) refuse_header(path, header.line, expected_header, header.views, ';', missing, "tobii");
  RawGaze raw;
  raw.device = "Tobii (Pro SDK CSV)";
  raw.time_column = "device_time_stamp";
  long both = 0, one = 0;
  const int c_system = find_column(header.views, {"system_time_stamp"});
  DataRows rows(in, {.count = header.names.size(), .exact = true}, report);
  while (rows.next()) {
    if (rows.first()) rows.reserve(raw.samples);
    if (!rows.fits()) continue;
    auto field = [&](int c) { return rows.field(c); };
    RawGazeSample s;
    s.line = rows.line();
    auto t = parse_int(field(c_time));
    if (!t) {
      rows.error("device_time_stamp", "expected an integer time in us, found " + describe_field(field(c_time)));
      continue;
    }
    s.t = static_cast<double>(*t) / 1e6;  // a division rounds once: 16667 us -> 0.016667 s exactly as written
    // The computer's clock beside the tracker's: Unix us on the machines that write these files
    // (a value between 2000 and 2100 says so), printed with about 1 ms of precision.
    if (c_system >= 0 && !raw.clock) {
      auto sys = parse_double(field(c_system));
      if (sys && *sys / 1e6 > 946684800 && *sys / 1e6 < 4102444800)
        raw.clock = make_clock(*sys / 1e6 - s.t, "utc", "system_time_stamp (Unix us) of the first row");
    }
    auto lv = parse_validity(field(c_lv)), rv = parse_validity(field(c_rv));
    if (!lv || !rv) {
      rows.error(!lv ? "left_gaze_point_validity" : "right_gaze_point_validity",
                 "expected 1 or 0, found " + describe_field(!lv ? field(c_lv) : field(c_rv)));
      continue;
    }
    auto lp = parse_tuple(field(c_lp)), rp = parse_tuple(field(c_rp));
    if (!lp || !rp) {
      rows.error(!lp ? "left_gaze_point_on_display_area" : "right_gaze_point_on_display_area",
                 "expected a point like '(0.5, 0.5)', found " + describe_field(!lp ? field(c_lp) : field(c_rp)));
      continue;
    }
    const bool l_ok = *lv && std::isfinite(lp->x) && std::isfinite(lp->y);
    const bool r_ok = *rv && std::isfinite(rp->x) && std::isfinite(rp->y);
    Point p;
    if (l_ok && r_ok) {
      p = {(lp->x + rp->x) / 2, (lp->y + rp->y) / 2};
      ++both;
    } else if (l_ok) {
      p = *lp;
      ++one;
    } else if (r_ok) {
      p = *rp;
      ++one;
    }
    if (!l_ok && !r_ok)
      report.invalid.add("neither eye valid", s.line);
    else if (p.x < 0 || p.x > 1 || p.y < 0 || p.y > 1)
      report.invalid.add("outside the display area", s.line);
    else {
      s.valid = true;
      s.x = static_cast<float>(p.x);
      s.y = static_cast<float>(p.y);
    }
    raw.samples.push_back(s);
  }
  rows.throw_if_errors();
  report.conversions.push_back("time: device_time_stamp us / 1e6 = s");
  report.conversions.push_back("x, y: display-area points (origin top-left, as gaze.csv), averaged over both eyes in " +
                               std::to_string(both) + " rows, one eye in " + std::to_string(one) + " rows");
  report.conversions.push_back(
      "valid = an eye's gaze_point_validity 1 with a finite point inside the display area [0,1]");
  return raw;
}

}  // namespace gd
