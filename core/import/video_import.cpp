#include "core/import/video_import.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/drive/drive_writer.hpp"
#include "core/drive/video_index.hpp"
#include "core/import/data_rows.hpp"
#include "core/import/text_table.hpp"
#include "core/labels/label_store.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/stats.hpp"

namespace gd {

namespace fs = std::filesystem;

std::optional<double> steering_unit_scale(const std::string& unit) {
  if (unit == "deg") return 1.0;
  if (unit == "rad") return 180.0 / std::numbers::pi;
  if (unit.rfind("norm:", 0) == 0) {
    auto k = parse_double(std::string_view(unit).substr(5));
    if (k && std::isfinite(*k) && *k > 0) return *k;
  }
  return std::nullopt;
}

namespace {

struct SignalRow {
  double t = 0, steering = 0, speed = 0;
  bool button = false;
};

struct Signals {
  std::vector<SignalRow> rows;
  bool timed = false, has_speed = false, has_button = false;
  std::string speed_name, button_name;
};

std::optional<double> speed_scale(const std::string& unit) {
  if (unit == "m/s") return 1.0;
  if (unit == "km/h") return 1 / 3.6;
  if (unit == "mph") return 0.44704;
  return std::nullopt;
}

Signals read_signals(const VideoImportOptions& o, double steer_scale, double v_scale, ImportReport& report) {
  const std::string path = o.signals->string();
  const std::string expected =
      "a header naming the columns (" + o.steering_column + (o.time_column.empty() ? "" : ", " + o.time_column) + ")";
  TableReader in(path);
  start_table(in, expected);
  const Header header(in.row());
  Signals s;
  const int c_steer = find_column(header.views, {o.steering_column});
  const int c_time = o.time_column.empty() ? -1 : find_column(header.views, {o.time_column});
  s.speed_name = o.speed_column.empty() ? "speed" : o.speed_column;
  s.button_name = o.overtake_column.empty() ? "overtake_button" : o.overtake_column;
  const int c_speed = find_column(header.views, {s.speed_name});
  const int c_button = find_column(header.views, {s.button_name});
  std::string missing = missing_columns({{c_steer, o.steering_column}});
  if (!o.time_column.empty() && c_time < 0) missing += (missing.empty() ? "" : ", ") + o.time_column;
  if (!o.speed_column.empty() && c_speed < 0) missing += (missing.empty() ? "" : ", ") + o.speed_column;
  if (!o.overtake_column.empty() && c_button < 0) missing += (missing.empty() ? "" : ", ") + o.overtake_column;
  if (!missing.empty()) refuse_header(path, header.line, expected, header.views, ',', missing, "video");
  s.timed = c_time >= 0;
  s.has_speed = c_speed >= 0;
  s.has_button = c_button >= 0;
  DataRows data(in, {.count = header.names.size(), .exact = false}, report);
  while (data.next()) {
    if (data.first()) data.reserve(s.rows);
    if (!data.fits()) continue;
    SignalRow r;
    std::optional<double> t = 0.0, st, v = 0.0;
    if (s.timed) t = data.finite_number(c_time, o.time_column, "a finite time in s");
    st = data.finite_number(c_steer, o.steering_column, "a finite steering angle");
    if (s.has_speed) v = data.finite_number(c_speed, s.speed_name, "a finite speed");
    if (!t || !st || !v) continue;
    if (s.has_button) {
      const std::string_view b = trim(data.field(c_button));
      if (b == "1" || b == "true" || b == "True")
        r.button = true;
      else if (!(b == "0" || b == "false" || b == "False" || b.empty())) {
        data.error(s.button_name, "expected 0 or 1, found '" + escape_bytes(b) + "'");
        continue;
      }
    }
    if (s.timed && !s.rows.empty() && !(*t > s.rows.back().t)) {
      data.error(o.time_column, "expected a time after the previous row's (" + shortest(s.rows.back().t) +
                                    " s), found " + shortest(*t));
      continue;
    }
    r.t = *t;
    r.steering = *st * steer_scale;
    r.speed = *v * v_scale;
    s.rows.push_back(r);
  }
  data.throw_if_errors();
  if (s.rows.empty()) throw InputError(path, 0, "", "expected at least one data row, found none");
  return s;
}

void add_uncovered(std::vector<std::pair<long, long>>& ranges, long frame) {
  if (!ranges.empty() && ranges.back().second == frame)
    ++ranges.back().second;
  else
    ranges.emplace_back(frame, frame + 1);
}

std::string ranges_text(const std::vector<std::pair<long, long>>& ranges) {
  std::string s;
  for (std::size_t i = 0; i < ranges.size() && i < 5; ++i)
    s += (i ? ", " : "") + std::to_string(ranges[i].first) +
         (ranges[i].second - 1 > ranges[i].first ? "-" + std::to_string(ranges[i].second - 1) : "");
  if (ranges.size() > 5) s += ", ... (" + std::to_string(ranges.size()) + " ranges)";
  return s;
}

}  // namespace

VideoImportResult import_video(const VideoImportOptions& o, const std::function<void(long, long)>& progress) {
  const auto steer_scale = steering_unit_scale(o.steering_unit);
  if (!steer_scale)
    throw InputError("", 0, "--steering-unit",
                     "expected deg, rad or norm:K (K > 0 degrees), found '" + o.steering_unit + "'");
  const auto v_scale = speed_scale(o.speed_unit);
  if (!v_scale) throw InputError("", 0, "--speed-unit", "expected m/s, km/h or mph, found '" + o.speed_unit + "'");
  if (o.fps && !(std::isfinite(*o.fps) && *o.fps > 0 && *o.fps <= max_fps))
    throw InputError("", 0, "--fps", "expected a rate from 0 to " + shortest(max_fps) + ", found " + shortest(*o.fps));
  if (!std::isfinite(o.offset_s)) throw InputError("", 0, "--offset", "expected a finite number of seconds");

  VideoImportResult result;
  ImportReport& report = result.report;
  report.importer = "video";
  report.input = o.video.string();
  report.drive = o.out.string();

  // Everything is read and checked before the drive folder is touched.
  const VideoIndex ix = build_video_index(o.video, progress);
  const long n = ix.frame_count();
  std::vector<double> t(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i)
    t[static_cast<std::size_t>(i)] =
        o.fps ? static_cast<double>(i) / *o.fps : (ix.pts_ms[static_cast<std::size_t>(i)] - ix.pts_ms.front()) / 1000.0;
  report.median_interval_s = median_step(t);
  report.rate_hz = n > 1 ? static_cast<double>(n - 1) / t.back() : (o.fps ? *o.fps : ix.container_fps);
  report.drive_rate_hz = o.fps                          ? *o.fps
                         : report.median_interval_s > 0 ? 1.0 / report.median_interval_s
                         : ix.container_fps > 0         ? ix.container_fps
                                                        : 25.0;

  std::vector<FrameRow> rows(static_cast<std::size_t>(n));
  ResampleCounts counts;
  std::optional<Signals> sig;
  if (o.signals) sig = read_signals(o, *steer_scale, *v_scale, report);
  double gap_limit = INFINITY;
  if (sig && sig->timed && sig->rows.size() > 1) {
    std::vector<double> ts;
    for (const auto& r : sig->rows) ts.push_back(r.t);
    gap_limit = 5 * median_step(ts);
  }
  for (long i = 0; i < n; ++i) {
    FrameRow& r = rows[static_cast<std::size_t>(i)];
    r.t = t[static_cast<std::size_t>(i)];
    if (!sig) {
      add_uncovered(result.uncovered, i);
      continue;
    }
    const auto& s = sig->rows;
    if (!sig->timed) {  // row i is frame i
      if (i < static_cast<long>(s.size())) {
        r.steering = s[static_cast<std::size_t>(i)].steering, r.speed = s[static_cast<std::size_t>(i)].speed;
        r.overtake_button = s[static_cast<std::size_t>(i)].button;
        ++counts.matched;
      } else {
        const SignalRow& last = s.back();
        r.steering = last.steering, r.speed = last.speed;
        ++counts.held;
        add_uncovered(result.uncovered, i);
      }
      continue;
    }
    const double tau = r.t - o.offset_s;  // the frame's time on the table's clock
    auto it = std::lower_bound(s.begin(), s.end(), tau, [](const SignalRow& a, double v) { return a.t < v; });
    const SignalRow* exact = nullptr;
    if (it != s.end() && std::abs(it->t - tau) <= 1e-3) exact = &*it;
    if (!exact && it != s.begin() && std::abs((it - 1)->t - tau) <= 1e-3) exact = &*(it - 1);
    if (exact) {
      r.steering = exact->steering, r.speed = exact->speed, r.overtake_button = exact->button;
      ++counts.matched;
      continue;
    }
    if (it == s.begin() || it == s.end()) {
      const SignalRow& edge = it == s.begin() ? s.front() : s.back();
      r.steering = edge.steering, r.speed = edge.speed;
      ++counts.held;
      add_uncovered(result.uncovered, i);
      continue;
    }
    const SignalRow &a = *(it - 1), &b = *it;
    counts.max_gap_s = std::max(counts.max_gap_s, b.t - a.t);
    if (b.t - a.t > gap_limit) {
      const SignalRow& near = tau - a.t <= b.t - tau ? a : b;
      r.steering = near.steering, r.speed = near.speed;
      ++counts.held;
      add_uncovered(result.uncovered, i);
      continue;
    }
    const double w = (tau - a.t) / (b.t - a.t);
    r.steering = a.steering + w * (b.steering - a.steering);
    r.speed = a.speed + w * (b.speed - a.speed);
    r.overtake_button = a.button;
    ++counts.interpolated;
  }
  if (sig && !sig->timed && static_cast<long>(sig->rows.size()) > n)
    counts.rows_unused = static_cast<long>(sig->rows.size()) - n;
  report.resampled = counts;

  DriveMeta meta;
  meta.name = folder_name_of(o.out);
  meta.track = o.track;
  meta.source = "video " + o.video.filename().string();
  meta.fps = report.drive_rate_hz;
  meta.frames = FrameKind::video;
  meta.width = ix.width;
  meta.height = ix.height;
  std::error_code ec;
  nlohmann::json imp = {{"from", "video"},
                        {"file", fs::absolute(o.video, ec).lexically_normal().string()},
                        {"frame_times", o.fps ? "i / " + shortest(*o.fps) + " s (--fps)" : "the video's own"}};
  if (o.signals) {
    imp["signals"] = fs::absolute(*o.signals, ec).lexically_normal().string();
    imp["steering_column"] = o.steering_column;
    imp["steering_unit"] = o.steering_unit;
    imp["offset_s"] = o.offset_s;
  }
  meta.extra["import"] = imp;
  std::string ext = o.video.extension().string();
  DriveWriter writer(o.out, meta, o.force);
  writer.set_recovery_column(false);
  writer.set_video_file(o.video, "video" + ext);
  for (const FrameRow& r : rows) writer.add_frame_row(r);
  writer.finish();
  report.written = n;
  // The index of the drive's own copy, so that the first open need not decode the video again.
  save_video_index(o.out / ("video" + ext), o.out / ".gazedrop", ix);

  if (!result.uncovered.empty()) {
    Problems p;
    Drive d = Drive::open(o.out, p);
    LabelStore store = LabelStore::open_for_edit(d, p);
    for (auto [a, b] : result.uncovered) store.apply(LabelEdit::exclude(a, b));
    store.save();
  }

  report.conversions.push_back(
      "frames: " + std::to_string(n) + " of the video (" + std::to_string(ix.keys.size()) + " key frames), " +
      std::to_string(ix.width) + "x" + std::to_string(ix.height) + ", in the drive as video" + ext + "; frame times " +
      (o.fps ? "i / " + shortest(*o.fps) + " s (--fps)" : std::string("from the video's presentation times")) +
      ", drive.json fps " + fixed(report.drive_rate_hz, 3) + " (the median step)");
  if (sig) {
    report.conversions.push_back(
        "steering: " + o.steering_column + " in " + o.steering_unit +
        (*steer_scale == 1 ? std::string(" (as is)") : " * " + shortest(*steer_scale) + " = deg"));
    if (sig->has_speed)
      report.conversions.push_back("speed: " + sig->speed_name + " in " + o.speed_unit +
                                   (*v_scale == 1 ? std::string(" (as is)") : " * " + shortest(*v_scale) + " = m/s"));
    else
      report.notes.push_back("no " + sig->speed_name + " column: speed 0");
    if (sig->has_button)
      report.conversions.push_back("overtake button: " + sig->button_name + " (the row at or before each frame)");
    report.conversions.push_back(sig->timed ? "time: " + o.time_column + " + " + shortest(o.offset_s) +
                                                  " s (--offset) = the video's time; a row within 1 ms of a frame is "
                                                  "matched, else interpolated between the rows around it"
                                            : std::string("time: none; row i is frame i"));
    if (counts.rows_unused > 0)
      report.notes.push_back(std::to_string(counts.rows_unused) + " rows after the last frame were not used");
  } else {
    report.notes.push_back("no --steering table: steering and speed are 0");
  }
  if (!result.uncovered.empty())
    report.notes.push_back((result.uncovered.size() == 1 && result.uncovered[0].second - result.uncovered[0].first == 1
                                ? "frame "
                                : "frames ") +
                           ranges_text(result.uncovered) +
                           " have no steering from the table: labelled exclude in labels.json (training skips "
                           "them; the review TUI shows them)");
  return result;
}

}  // namespace gd
