// DATAD feature CSVs (feature_0.csv, ...): a driver in a CARLA simulator at ~70 Hz; `time` is Unix
// time in s, `ScreenPoint2D_x/_y` the gaze point in pixels of the surround screen (origin top-left),
// normalised by --frame-size (required: the screen's size is not in the file). DATAD's processing
// script joins three 1920-pixel-wide screens (ScreenMiddle + 1920, ScreenRight + 3840) into one x.
#include <cmath>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"

namespace gd {

RawGaze read_datad_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected_header = "a header with time, ScreenPoint2D_x, ScreenPoint2D_y";
  TableReader in(path);
  start_table(in, expected_header);
  const Header header(in.row());
  const int c_time = find_column(header.views, {"time"});
  const int c_x = find_column(header.views, {"ScreenPoint2D_x"});
  const int c_y = find_column(header.views, {"ScreenPoint2D_y"});
  const std::string missing = missing_columns({{c_time, "time"}, {c_x, "ScreenPoint2D_x"}, {c_y, "ScreenPoint2D_y"}});
  if (!missing.empty()) refuse_header(path, header.line, expected_header, header.views, ',', missing, "datad");
  if (!o.frame_size)
    throw InputError(path, 0, "--frame-size",
                     "expected the surround screen's size in pixels, found none: DATAD gives the gaze point in "
                     "pixels of three screens side by side (1920 wide each, so 5760; e.g. --frame-size 5760x1010) "
                     "and the file does not state the size");
  const FrameSize size = *o.frame_size;
  RawGaze raw;
  raw.device = "DATAD (CARLA surround screen)";
  raw.time_column = "time";
  raw.clock = make_clock(0, "utc", "DATAD's time column (Unix s)");
  DataRows rows(in, {.count = header.names.size(), .exact = true}, report);
  while (rows.next()) {
    if (rows.first()) rows.reserve(raw.samples);
    if (!rows.fits()) continue;
    RawGazeSample s;
    s.line = rows.line();
    auto t = rows.finite_number(c_time, "time", "a finite Unix time in s");
    if (!t) continue;
    s.t = *t;
    double x, y;
    if (!rows.position(c_x, c_y, "ScreenPoint2D_x", "ScreenPoint2D_y", "a number of pixels (or empty or NaN when lost)",
                       x, y))
      continue;
    if (!std::isfinite(x) || !std::isfinite(y))
      report.invalid.add("position NaN or empty", s.line);
    else if (x < 0 || x > size.width || y < 0 || y > size.height)
      report.invalid.add("outside the screen", s.line);
    else {
      s.valid = true;
      s.x = static_cast<float>(x / size.width);
      s.y = static_cast<float>(y / size.height);
    }
    raw.samples.push_back(s);
  }
  rows.throw_if_errors();
  report.conversions.push_back("time: time (Unix s)");
  report.conversions.push_back("x, y: ScreenPoint2D_x / " + std::to_string(size.width) + ", ScreenPoint2D_y / " +
                               std::to_string(size.height) + " (--frame-size), origin top-left");
  return raw;
}

}  // namespace gd
