// DATAD feature CSVs (feature_0.csv, ...): a driver in a CARLA simulator at ~70 Hz; `time` is Unix
// time in s, `ScreenPoint2D_x/_y` the gaze point in pixels of the surround screen (origin top-left),
// normalised by --frame-size (required: the screen's size is not in the file). DATAD's processing
// script joins three 1920-pixel-wide screens (ScreenMiddle + 1920, ScreenRight + 3840) into one x.
#include <cmath>

#include "core/import/gaze_import.hpp"
#include "core/import/table_reader.hpp"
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
  if (c_time < 0 || c_x < 0 || c_y < 0) {
    std::string missing;
    auto need = [&](int c, const char* name) { if (c < 0) missing += std::string(missing.empty() ? "" : ", ") + name; };
    need(c_time, "time");
    need(c_x, "ScreenPoint2D_x");
    need(c_y, "ScreenPoint2D_y");
    refuse_header(path, header.line, expected_header, header.views, ',', missing, "datad");
  }
  if (!o.frame_size)
    throw InputError(path, 0, "--frame-size",
                     "expected the surround screen's size in pixels, found none: DATAD gives the gaze point in "
                     "pixels of three screens side by side (1920 wide each, so 5760; e.g. --frame-size 5760x1080) "
                     "and the file does not state the size");
  const FrameSize size = *o.frame_size;
  RawGaze raw;
  raw.device = "DATAD (CARLA surround screen)";
  raw.time_column = "time";
  const std::size_t ncol = header.names.size();
  Problems problems;
  while (in.next()) {
    const CsvRow& row = in.row();
    if (raw.samples.empty()) raw.samples.reserve(in.estimated_rows());
    ++report.rows_read;
    if (row.fields.size() != ncol) {
      if (in.last() && row.fields.size() < ncol) report.rejected.add("truncated last row", row.line);
      else problems.error(path, row.line, "", "expected " + std::to_string(ncol) + " fields like the header, found " + std::to_string(row.fields.size()));
      continue;
    }
    auto field = [&](int c) { return row.fields[static_cast<std::size_t>(c)]; };
    RawGazeSample s;
    s.line = row.line;
    auto t = parse_double(field(c_time));
    if (!t || !std::isfinite(*t)) {
      problems.error(path, row.line, "time", "expected a finite Unix time in s, found " + describe_field(field(c_time)));
      continue;
    }
    s.t = *t;
    auto x = field(c_x).empty() ? std::optional<double>(NAN) : parse_double(field(c_x));
    auto y = field(c_y).empty() ? std::optional<double>(NAN) : parse_double(field(c_y));
    if (!x || !y) {
      problems.error(path, row.line, !x ? "ScreenPoint2D_x" : "ScreenPoint2D_y",
                     "expected a number of pixels (or empty or NaN when lost), found " + describe_field(!x ? field(c_x) : field(c_y)));
      continue;
    }
    if (!std::isfinite(*x) || !std::isfinite(*y)) report.invalid.add("position NaN or empty", row.line);
    else if (*x < 0 || *x > size.width || *y < 0 || *y > size.height) report.invalid.add("outside the screen", row.line);
    else {
      s.valid = true;
      s.x = static_cast<float>(*x / size.width);
      s.y = static_cast<float>(*y / size.height);
    }
    raw.samples.push_back(s);
  }
  if (problems.has_errors()) throw InputError(problems);
  report.conversions.push_back("time: time (Unix s)");
  report.conversions.push_back("x, y: ScreenPoint2D_x / " + std::to_string(size.width) + ", ScreenPoint2D_y / " +
                               std::to_string(size.height) + " (--frame-size), origin top-left");
  return raw;
}

}  // namespace gd
