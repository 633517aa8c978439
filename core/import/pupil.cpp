// Pupil Player's raw-data export gaze_positions.csv, with the new column names
// (gaze_timestamp, world_index, ...) or the old ones (timestamp, index, ...). norm_pos has its origin
// bottom-left, so y flips; samples below --min-confidence are kept with valid = 0.
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_parse.hpp"

namespace gd {

namespace fs = std::filesystem;

// The recording's info.player.json (beside the export or up to two folders above it, as Pupil
// Player lays out recording/exports/000/): Pupil time + start_time_system_s - start_time_synced_s
// is the recording machine's Unix time.
static std::optional<Clock> pupil_recording_clock(const std::string& path, ImportReport& report) {
  fs::path dir = fs::path(path).parent_path();
  for (int up = 0; up < 3; ++up, dir = dir.parent_path()) {
    const fs::path info = dir / "info.player.json";
    std::error_code ec;
    if (!fs::is_regular_file(info, ec)) {
      if (dir.empty() || dir == dir.parent_path()) break;
      continue;
    }
    Problems p;
    std::optional<nlohmann::json> j;
    try {
      j = parse_json(read_file(info, 1 << 20), info.string(), p);
    } catch (const InputError&) {
    }
    if (j && j->is_object() && j->contains("start_time_system_s") && j->contains("start_time_synced_s") &&
        (*j)["start_time_system_s"].is_number() && (*j)["start_time_synced_s"].is_number()) {
      const double sys = (*j)["start_time_system_s"].get<double>(), syn = (*j)["start_time_synced_s"].get<double>();
      if (std::isfinite(sys) && std::isfinite(syn)) {
        report.conversions.push_back("clock: " + info.string() + ": Unix time = Pupil time + " + shortest(sys) +
                                     " (start_time_system_s) - " + shortest(syn) + " (start_time_synced_s)");
        return make_clock(sys - syn, "utc", info.filename().string() + " start_time_system_s");
      }
    }
    report.notes.push_back(info.string() + " has no numeric start_time_system_s and start_time_synced_s: no clock");
    return std::nullopt;
  }
  return std::nullopt;
}

void set_pupil_point(double x, double y, double confidence, double min_confidence, const std::string& below,
                     RawGazeSample& s, ImportReport& report) {
  const double yt = 1.0 - y;  // norm_pos: origin bottom-left; gaze.csv: top-left
  // A sample is counted under every reason that applies (docs/importers.md): "confidence below"
  // counts every such sample, also those outside the frame.
  const bool lost = !std::isfinite(x) || !std::isfinite(y);
  const bool outside = !lost && (x < 0 || x > 1 || yt < 0 || yt > 1);
  const bool unsure = confidence < min_confidence;
  if (lost) report.invalid.add("position NaN or empty", s.line);
  if (outside) report.invalid.add("outside the world frame", s.line);
  if (unsure) report.invalid.add(below, s.line);
  if (!lost && !outside && !unsure) {
    s.valid = true;
    s.x = static_cast<float>(x);
    s.y = static_cast<float>(yt);
  }
}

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
  const std::string missing = missing_columns({{c_time, "gaze_timestamp/timestamp"},
                                               {c_index, "world_index/index"},
                                               {c_conf, "confidence"},
                                               {c_x, "norm_pos_x"},
                                               {c_y, "norm_pos_y"}});
  if (!missing.empty()) {
    // Pupil Player's other exports of the same folder.
    if (find_column(header.views, {"start_timestamp"}) >= 0 && find_column(header.views, {"duration"}) >= 0 &&
        find_column(header.views, {"norm_pos_x"}) >= 0) {
      RawGaze raw = read_pupil_fixations(path, o, report);
      raw.clock = pupil_recording_clock(path, report);
      return raw;
    }
    if (find_column(header.views, {"start_timestamp"}) >= 0 && find_column(header.views, {"end_timestamp"}) >= 0)
      throw InputError(path, header.line, "",
                       "expected gaze positions, found a Pupil blinks.csv (blinks, not gaze): import "
                       "gaze_positions.csv or fixations.csv; a blinks.csv beside gaze_positions.csv marks the samples "
                       "during each blink invalid");
    refuse_header(path, header.line, expected_header, header.views, ',', missing, "pupil");
  }
  const bool old_names = header.names[static_cast<std::size_t>(c_time)] == "timestamp";
  RawGaze raw;
  raw.device = "Pupil Labs (Pupil Player export)";
  raw.time_column = header.names[static_cast<std::size_t>(c_time)];
  raw.index_column = header.names[static_cast<std::size_t>(c_index)];
  const std::size_t needed = static_cast<std::size_t>(std::max({c_time, c_index, c_conf, c_x, c_y})) + 1;
  const std::string below = "confidence below " + shortest(o.min_confidence);
  DataRows rows(in, {.count = needed}, report);
  while (rows.next()) {
    if (rows.first()) rows.reserve(raw.samples);
    if (!rows.fits()) continue;
    RawGazeSample s;
    s.line = rows.line();
    auto t = rows.finite_number(c_time, raw.time_column, "a finite time in s");
    if (!t) continue;
    s.t = *t;
    auto index = parse_int(rows.field(c_index));
    if (!index || *index < 0) {
      rows.error(raw.index_column, "expected a frame index >= 0, found " + describe_field(rows.field(c_index)));
      continue;
    }
    s.index = static_cast<long>(*index);
    auto conf = parse_double(rows.field(c_conf));
    if (!conf || !(*conf >= 0 && *conf <= 1)) {
      rows.error("confidence", "expected a confidence in [0,1], found " + describe_field(rows.field(c_conf)));
      continue;
    }
    double x, y;
    if (!rows.position(c_x, c_y, "norm_pos_x", "norm_pos_y", "a number (or empty or NaN when lost)", x, y)) continue;
    set_pupil_point(x, y, *conf, o.min_confidence, below, s, report);
    raw.samples.push_back(s);
  }
  rows.throw_if_errors();
  report.conversions.push_back(std::string(old_names ? "old" : "new") + " Pupil column names (" + raw.time_column +
                               ", " + raw.index_column + ", confidence, norm_pos_x, norm_pos_y)");
  report.conversions.push_back(
      "y = 1 - norm_pos_y (Pupil's origin is bottom-left, gaze.csv's top-left); x = norm_pos_x");
  report.conversions.push_back(
      "valid = confidence >= " + shortest(o.min_confidence) +
      " (--min-confidence) and the point inside the world frame; the others kept with valid = 0");
  report.conversions.push_back("time: " + raw.time_column + " in s (Pupil time)");
  const fs::path blinks = fs::path(path).parent_path() / "blinks.csv";
  std::error_code ec;
  if (fs::is_regular_file(blinks, ec)) apply_pupil_blinks(raw, blinks.string(), report);
  raw.clock = pupil_recording_clock(path, report);
  return raw;
}

}  // namespace gd
