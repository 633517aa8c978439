#include "core/import/datad_drive.hpp"

#include <algorithm>
#include <cmath>

#include "core/drive/drive_writer.hpp"
#include "core/import/clock.hpp"
#include "core/import/data_rows.hpp"
#include "core/util/format.hpp"
#include "core/util/stats.hpp"

namespace gd {

namespace fs = std::filesystem;

ImportReport import_datad_drive(const DatadDriveOptions& o) {
  if (!(std::isfinite(o.steering_scale_deg) && o.steering_scale_deg != 0))
    throw InputError("", 0, "--steering-scale",
                     "expected a non-zero number of degrees, found " + shortest(o.steering_scale_deg));
  ImportReport report;
  report.importer = "datad-drive";
  report.input = o.file.string();
  report.drive = o.out.string();
  // The gaze first: the same reader as `import gaze --format datad` (it needs --frame-size).
  GazeReadOptions gro;
  gro.frame_size = o.frame_size;
  ImportReport gaze_report;
  const RawGaze gaze = read_datad_gaze(o.file.string(), gro, gaze_report);

  const std::string expected_header = "a header with time, steering (and main_car_speed(km/h))";
  TableReader in(o.file.string());
  start_table(in, expected_header);
  const Header header(in.row());
  const int c_time = find_column(header.views, {"time"}), c_steer = find_column(header.views, {"steering"}),
            c_speed = find_column(header.views, {"main_car_speed(km/h)"}),
            c_tor = find_column(header.views, {"TOR_flag"});
  const std::string missing = missing_columns({{c_time, "time"}, {c_steer, "steering"}});
  if (!missing.empty())
    refuse_header(o.file.string(), header.line, expected_header, header.views, ',', missing, "datad");
  std::vector<FrameRow> rows;
  long tor_rows = 0;
  double t0 = NAN;
  DataRows data(in, {.count = header.names.size(), .exact = true}, report);
  while (data.next()) {
    if (data.first()) data.reserve(rows);
    if (!data.fits()) continue;
    auto t = data.finite_number(c_time, "time", "a finite Unix time in s");
    auto s = data.finite_number(c_steer, "steering", "a steer in [-1, 1]");
    auto v = c_speed >= 0 ? data.finite_number(c_speed, "main_car_speed(km/h)", "a speed in km/h")
                          : std::optional<double>(0.0);
    if (!t || !s || !v) continue;
    if (*s < -1 || *s > 1) {
      data.error("steering", "expected a steer in [-1, 1], found " + shortest(*s));
      continue;
    }
    if (std::isnan(t0)) t0 = *t;
    if (!rows.empty() && !(*t - t0 > rows.back().t)) {
      data.error("time", "expected a time after the previous row's, found " + shortest(*t));
      continue;
    }
    FrameRow r;
    r.t = *t - t0;
    r.steering = *s * o.steering_scale_deg;
    r.speed = *v / 3.6;
    rows.push_back(r);
    if (c_tor >= 0) tor_rows += trim(data.field(c_tor)) == "1";
  }
  data.throw_if_errors();
  if (rows.size() < 2)
    throw InputError(o.file.string(), 0, "", "expected at least 2 data rows, found " + std::to_string(rows.size()));

  std::vector<double> times;
  for (const FrameRow& r : rows) times.push_back(r.t);
  report.median_interval_s = median_step(times);
  report.rate_hz = static_cast<double>(rows.size() - 1) / rows.back().t;
  // The mean rate, not the median step's: DATAD's steps are uneven (mostly 12 ms, some much longer),
  // and the drive's fps is what makes "1 s" in the TUI one second.
  report.drive_rate_hz = report.rate_hz;

  std::vector<GazeSample> samples;
  samples.reserve(gaze.samples.size());
  for (const RawGazeSample& g : gaze.samples) {
    GazeSample s;
    s.t = g.t - t0;  // the same Unix clock as the rows
    s.valid = g.valid;
    s.x = g.valid ? g.x : NAN;
    s.y = g.valid ? g.y : NAN;
    samples.push_back(s);
  }
  report.invalid = gaze_report.invalid;
  report.pairing = "recorded";
  report.alignment = "none needed: the gaze and the rows share DATAD's time column";
  report.valid =
      static_cast<long>(std::count_if(samples.begin(), samples.end(), [](const GazeSample& s) { return s.valid; }));

  DriveMeta meta;
  meta.name = folder_name_of(o.out);
  meta.track = o.track;
  meta.source = "datad " + o.file.string();
  meta.fps = report.drive_rate_hz;
  meta.frames = FrameKind::none;
  meta.width = o.frame_size->width;  // the gaze maps' frame: the surround screen
  meta.height = o.frame_size->height;
  meta.gaze = GazeInfo{report.drive_rate_hz, gaze.device, "recorded"};
  std::error_code ec;
  meta.extra["import"] = {{"from", "datad"},
                          {"file", fs::absolute(o.file, ec).lexically_normal().string()},
                          {"steering_scale_deg", o.steering_scale_deg},
                          {"steering_original", "CARLA steer in [-1, 1]"},
                          {"t0_unix_s", t0},
                          {"tor_rows", tor_rows}};
  meta.extra["clock"] = to_json(make_clock(t0, "utc", "DATAD's time column (Unix s)"));
  DriveWriter writer(o.out, meta, o.force);
  writer.set_recovery_column(false);
  for (const FrameRow& r : rows) writer.add_frame_row(r);
  writer.set_gaze(samples);
  writer.finish();
  report.written = static_cast<long>(rows.size());

  report.conversions.push_back("frames: none (DATAD has no images); one frame row per data row, " +
                               std::to_string(rows.size()) + " rows, " + fixed(report.drive_rate_hz, 2) +
                               " fps in drive.json (their mean rate)");
  report.conversions.push_back("time: time (Unix s) - the first row's (" + fixed(t0, 3) + " s)");
  report.conversions.push_back("steering: steer * " + shortest(o.steering_scale_deg) +
                               " = road-wheel degrees (--steering-scale; CARLA's positive steer is to the right, "
                               "as in gazedrop)");
  if (c_speed >= 0)
    report.conversions.push_back("speed: main_car_speed(km/h) / 3.6 = m/s");
  else
    report.notes.push_back("no main_car_speed(km/h) column: speed 0");
  for (const auto& c : gaze_report.conversions) report.conversions.push_back("gaze " + c);
  report.conversions.push_back("gaze: " + std::to_string(samples.size()) + " samples, " + std::to_string(report.valid) +
                               " valid, on the rows' clock");
  if (c_tor >= 0)
    report.notes.push_back("TOR_flag (take-over request) is set on " + std::to_string(tor_rows) + " of " +
                           std::to_string(rows.size()) +
                           " rows; it is not an overtake label, so it is kept in drive.json's import block only as a "
                           "count");
  return report;
}

}  // namespace gd
