// Pupil Player's raw-data export gaze_positions.csv, with the new column names
// (gaze_timestamp, world_index, ...) or the old ones (timestamp, index, ...). norm_pos has its origin
// bottom-left, so y flips; samples below --min-confidence are kept with valid = 0.
#include <cmath>

#include "core/import/gaze_import.hpp"
#include "core/import/table_reader.hpp"
#include "core/util/format.hpp"

namespace gd {

RawGaze read_pupil_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  const std::string expected_header =
      "a header with gaze_timestamp (or timestamp), world_index (or index), confidence, norm_pos_x, norm_pos_y";
  TableReader in(path);
  start_table(in, expected_header);
  const Header header(in.row());
  const int c_time = find_column(header.views, {"gaze_timestamp", "timestamp"});
  const int c_index = find_column(header.views, {"world_index", "index"});
  const int c_conf = find_column(header.views, {"confidence"});
  const int c_x = find_column(header.views, {"norm_pos_x"});
  const int c_y = find_column(header.views, {"norm_pos_y"});
  if (c_time < 0 || c_index < 0 || c_conf < 0 || c_x < 0 || c_y < 0) {
    std::string missing;
    auto need = [&](int c, const char* name) { if (c < 0) missing += std::string(missing.empty() ? "" : ", ") + name; };
    need(c_time, "gaze_timestamp/timestamp");
    need(c_index, "world_index/index");
    need(c_conf, "confidence");
    need(c_x, "norm_pos_x");
    need(c_y, "norm_pos_y");
    refuse_header(path, header.line, expected_header, header.views, ',', missing, "pupil");
  }
  const bool old_names = header.names[static_cast<std::size_t>(c_time)] == "timestamp";
  RawGaze raw;
  raw.device = "Pupil Labs (Pupil Player export)";
  raw.time_column = header.names[static_cast<std::size_t>(c_time)];
  raw.index_column = header.names[static_cast<std::size_t>(c_index)];
  const std::size_t needed = static_cast<std::size_t>(std::max({c_time, c_index, c_conf, c_x, c_y})) + 1;
  const std::string below = "confidence below " + shortest(o.min_confidence);
  Problems problems;
  while (in.next()) {
    const CsvRow& row = in.row();
    if (raw.samples.empty()) raw.samples.reserve(in.estimated_rows());
    ++report.rows_read;
    if (row.fields.size() < needed) {
      if (in.last()) {
        report.rejected.add("truncated last row", row.line);
        continue;
      }
      problems.error(path, row.line, "", "expected at least " + std::to_string(needed) + " fields, found " +
                                             std::to_string(row.fields.size()));
      continue;
    }
    auto field = [&](int c) { return row.fields[static_cast<std::size_t>(c)]; };
    RawGazeSample s;
    s.line = row.line;
    auto t = parse_double(field(c_time));
    if (!t || !std::isfinite(*t)) {
      problems.error(path, row.line, raw.time_column, "expected a finite time in s, found " + describe_field(field(c_time)));
      continue;
    }
    s.t = *t;
    auto index = parse_int(field(c_index));
    if (!index || *index < 0) {
      problems.error(path, row.line, raw.index_column, "expected a frame index >= 0, found " + describe_field(field(c_index)));
      continue;
    }
    s.index = static_cast<long>(*index);
    auto conf = parse_double(field(c_conf));
    if (!conf || !(*conf >= 0 && *conf <= 1)) {
      problems.error(path, row.line, "confidence", "expected a confidence in [0,1], found " + describe_field(field(c_conf)));
      continue;
    }
    auto x = field(c_x).empty() ? std::optional<double>(NAN) : parse_double(field(c_x));
    auto y = field(c_y).empty() ? std::optional<double>(NAN) : parse_double(field(c_y));
    if (!x || !y) {
      problems.error(path, row.line, !x ? "norm_pos_x" : "norm_pos_y",
                     "expected a number (or empty or NaN when lost), found " + describe_field(!x ? field(c_x) : field(c_y)));
      continue;
    }
    const double yt = 1.0 - *y;  // norm_pos: origin bottom-left; gaze.csv: top-left
    if (!std::isfinite(*x) || !std::isfinite(*y)) report.invalid.add("position NaN or empty", row.line);
    else if (*x < 0 || *x > 1 || yt < 0 || yt > 1) report.invalid.add("outside the world frame", row.line);
    else if (*conf < o.min_confidence) report.invalid.add(below, row.line);
    else {
      s.valid = true;
      s.x = static_cast<float>(*x);
      s.y = static_cast<float>(yt);
    }
    raw.samples.push_back(s);
  }
  if (problems.has_errors()) throw InputError(problems);
  report.conversions.push_back(std::string(old_names ? "old" : "new") + " Pupil column names (" + raw.time_column + ", " +
                               raw.index_column + ", confidence, norm_pos_x, norm_pos_y)");
  report.conversions.push_back("y = 1 - norm_pos_y (Pupil's origin is bottom-left, gaze.csv's top-left); x = norm_pos_x");
  report.conversions.push_back("valid = confidence >= " + shortest(o.min_confidence) +
                               " (--min-confidence) and the point inside the world frame; the others kept with valid = 0");
  report.conversions.push_back("time: " + raw.time_column + " in s (Pupil time)");
  return raw;
}

}  // namespace gd
