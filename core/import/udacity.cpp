#include "core/import/udacity.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/drive/drive_writer.hpp"
#include "core/drive/image_header.hpp"
#include "core/import/clock.hpp"
#include "core/import/data_rows.hpp"
#include "core/import/text_table.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

constexpr double kMphToMps = 0.44704;  // exactly, by the definition of the international mile

std::string basename_of(const std::string& p) {
  auto slash = p.find_last_of("/\\");
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

bool windows_absolute(const std::string& p) {
  return (p.size() >= 3 && std::isalpha(static_cast<unsigned char>(p[0])) && p[1] == ':' &&
          (p[2] == '\\' || p[2] == '/')) ||
         p.rfind("\\\\", 0) == 0;
}

std::string names_list(const std::vector<std::string>& names, std::size_t total) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 5; ++i) s += (i ? ", " : "") + names[i];
  if (total > 5) s += ", ...";
  return s;
}

struct LogRow {
  long line = 0;
  long ordinal = 0;  // 0-based data row, for the fallback times
  std::string path_as_written;
  fs::path image;
  double steering = 0, speed_mph = 0;
};

}  // namespace

std::optional<long long> udacity_name_time_ms(const std::string& file_name) {
  std::string stem = basename_of(file_name);
  auto dot = stem.rfind('.');
  if (dot != std::string::npos) stem = stem.substr(0, dot);
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    auto us = stem.find('_', start);
    parts.push_back(stem.substr(start, us == std::string::npos ? std::string::npos : us - start));
    if (us == std::string::npos) break;
    start = us + 1;
  }
  if (parts.size() < 7) return std::nullopt;
  long v[7];
  for (int i = 0; i < 7; ++i) {
    const std::string& p = parts[parts.size() - 7 + static_cast<std::size_t>(i)];
    auto n = parse_int(p);
    if (!n || p.empty() || p[0] == '+' || p[0] == '-') return std::nullopt;
    v[i] = static_cast<long>(*n);
  }
  // year month day hour minute second millisecond
  if (v[0] < 1970 || v[0] > 9999 || v[1] < 1 || v[1] > 12 || v[2] < 1 || v[2] > 31 || v[3] > 23 || v[4] > 59 ||
      v[5] > 60 || v[6] > 999)
    return std::nullopt;
  const long days = days_from_civil(v[0], static_cast<unsigned>(v[1]), static_cast<unsigned>(v[2]));
  return (static_cast<long long>(days) * 86400 + v[3] * 3600 + v[4] * 60 + v[5]) * 1000LL + v[6];
}

fs::path resolve_udacity_path(const std::string& as_written, const fs::path& log_dir, bool& fell_back) {
  fell_back = false;
  std::error_code ec;
  const fs::path fallback = log_dir / "IMG" / basename_of(as_written);
  if (windows_absolute(as_written)) {
    fell_back = true;
    return fallback;
  }
  std::string p = as_written;
  std::replace(p.begin(), p.end(), '\\', '/');  // "IMG\center_....jpg" from a Windows recording
  fs::path primary = fs::path(p).is_absolute() ? fs::path(p) : log_dir / p;
  if (fs::exists(primary, ec)) return primary;
  if (fs::exists(fallback, ec)) {
    fell_back = true;
    return fallback;
  }
  return primary;
}

namespace {

void check_options(const UdacityOptions& o) {
  if (o.camera != "center" && o.camera != "left" && o.camera != "right")
    throw InputError("", 0, "--camera", "expected center, left or right, found " + describe_field(o.camera));
  if (!std::isfinite(o.steering_scale_deg) || o.steering_scale_deg == 0)
    throw InputError("", 0, "--steering-scale",
                     "expected a non-zero number of degrees, found " + shortest(o.steering_scale_deg));
  if (!(o.fallback_fps > 0) || !std::isfinite(o.fallback_fps))
    throw InputError("", 0, "--fps", "expected a frame rate > 0, found " + shortest(o.fallback_fps));
}

const char* const kColumns[] = {"center", "left", "right", "steering", "throttle", "brake", "speed"};

// Where the log's columns are: by the header's names, or by position when there is none.
struct LogLayout {
  bool has_header = false;
  std::size_t header_fields = 7;  // for messages
  int c_cam = 0, c_steer = 3, c_speed = 6;
  std::string cam_field;  // the camera column for messages
};

// Reads the first row (a header, or the first data row) and refuses a file that is neither.
LogLayout read_layout(const TableReader& in, const UdacityOptions& o, const std::string& path) {
  const auto& row0 = in.row().fields;  // valid until the next row is read
  const long first_line = in.row().line;
  LogLayout l;
  l.header_fields = row0.size();
  l.has_header = find_column(row0, {"center"}) >= 0 || find_column(row0, {"steering"}) >= 0;
  l.c_cam = o.camera == "center" ? 0 : o.camera == "left" ? 1 : 2;
  if (l.has_header) {
    l.c_cam = find_column(row0, {o.camera});
    l.c_steer = find_column(row0, {"steering"});
    l.c_speed = find_column(row0, {"speed"});
    const std::string missing = missing_columns({{l.c_cam, o.camera}, {l.c_steer, "steering"}, {l.c_speed, "speed"}});
    if (!missing.empty())
      refuse_header(path, first_line, "a header 'center,left,right,steering,throttle,brake,speed' (or none)", row0, ',',
                    missing, "udacity");
  } else if (row0.size() < 7) {
    std::string msg =
        "expected 7 fields (center,left,right,steering,throttle,brake,speed) separated by ',' or ', ', found " +
        std::to_string(row0.size());
    const std::string& head = in.head();
    std::string sep = other_separator(head.substr(0, head.find('\n')), ',');
    if (!sep.empty()) msg += "; the fields seem separated by " + sep;
    std::string guess = guess_format(head, "udacity");
    if (!guess.empty()) msg += "; this looks like " + guess;
    throw InputError(path, first_line, "", msg);
  } else if (!parse_double(row0[3])) {
    // Neither our header nor a data row (its 4th field is no steering value): another kind of table.
    refuse_header(path, first_line,
                  "a header 'center,left,right,steering,throttle,brake,speed' or rows of those 7 fields", row0, ',',
                  "center, steering, speed", "udacity");
  }
  l.cam_field = l.has_header ? o.camera : o.camera + " (column " + std::to_string(l.c_cam + 1) + ")";
  return l;
}

// The data rows: the image path as written, the steering and the speed, checked.
std::vector<LogRow> read_log_rows(TableReader& in, const LogLayout& l, const UdacityOptions& o, ImportReport& report) {
  const std::size_t needed = static_cast<std::size_t>(std::max({l.c_cam, l.c_steer, l.c_speed})) + 1;
  const std::size_t expected_fields = l.has_header ? l.header_fields : 7;
  auto message = [&](const CsvRow& row) {
    return "expected " + std::to_string(expected_fields) + " fields, found " + std::to_string(row.fields.size());
  };
  DataRows rows(in, {.count = needed, .first_never_truncated = true, .message = message}, report, !l.has_header);
  std::vector<LogRow> log_rows;
  while (rows.next()) {
    if (rows.first()) rows.reserve(log_rows);
    const long ordinal = report.rows_read - 1;
    if (!rows.fits()) continue;
    LogRow lr;
    lr.line = rows.line();
    lr.ordinal = ordinal;
    lr.path_as_written = std::string(rows.field(l.c_cam));
    if (lr.path_as_written.empty()) {
      rows.error(l.cam_field, "expected the path of the " + o.camera + " image, found empty");
      continue;
    }
    auto steering = parse_double(rows.field(l.c_steer));
    if (!steering || !std::isfinite(*steering) || *steering < -1 || *steering > 1) {
      rows.error(kColumns[3], std::string(steering && std::isfinite(*steering)
                                              ? "expected a value in [-1,1] (the simulator's normalised steering)"
                                              : "expected a finite number in [-1,1]") +
                                  ", found " + describe_field(rows.field(l.c_steer)));
      continue;
    }
    auto speed = parse_double(rows.field(l.c_speed));
    if (!speed || !std::isfinite(*speed) || *speed < 0) {
      rows.error(kColumns[6], "expected a speed >= 0 in mph, found " + describe_field(rows.field(l.c_speed)));
      continue;
    }
    lr.steering = *steering;
    lr.speed_mph = *speed;
    log_rows.push_back(std::move(lr));
  }
  rows.throw_if_errors();
  if (log_rows.empty())
    throw InputError(in.path(), 0, "",
                     "expected at least one data row, found " + std::string(l.has_header ? "only the header" : "none"));
  return log_rows;
}

// The rows whose image exists and has a readable header, with those headers.
struct Images {
  std::vector<LogRow> kept;
  std::vector<ImageHeader> headers;
  long fell_back = 0;  // paths found as <logdir>/IMG/<basename>
};

// Resolves every row's image and reads its header (kind and size) without decoding it; refuses
// missing or unreadable images unless --skip-missing, and images that differ from the first.
Images check_images(std::vector<LogRow>& log_rows, const LogLayout& l, const UdacityOptions& o, const fs::path& log_dir,
                    ImportReport& report) {
  const std::string path = o.log.string();
  Images im;
  std::vector<std::string> missing, unreadable;
  std::size_t missing_total = 0, unreadable_total = 0;
  im.kept.reserve(log_rows.size());
  im.headers.reserve(log_rows.size());
  for (auto& lr : log_rows) {
    bool fb = false;
    lr.image = resolve_udacity_path(lr.path_as_written, log_dir, fb);
    im.fell_back += fb;
    std::error_code ec;
    if (!fs::exists(lr.image, ec)) {
      if (missing.size() < 5) missing.push_back(lr.path_as_written);
      ++missing_total;
      if (o.skip_missing) report.rejected.add("image missing", lr.line);
      continue;
    }
    std::string why;
    auto h = read_image_header(lr.image, &why);
    if (!h) {
      if (unreadable.size() < 5) unreadable.push_back(lr.path_as_written + " (" + why + ")");
      ++unreadable_total;
      if (o.skip_missing) report.rejected.add("image unreadable", lr.line);
      continue;
    }
    im.kept.push_back(lr);
    im.headers.push_back(*h);
  }
  const std::string& cam_field = l.cam_field;
  if (!o.skip_missing && (missing_total || unreadable_total)) {
    Problems p;
    if (missing_total)
      p.error(path, 0, cam_field,
              "expected every " + o.camera + " image, found " + std::to_string(missing_total) + " of " +
                  std::to_string(log_rows.size()) + " missing: " + names_list(missing, missing_total) +
                  " (looked relative to " + log_dir.string() + " and in its IMG/; --skip-missing imports the rest)");
    if (unreadable_total)
      p.error(path, 0, cam_field,
              "expected JPEG or PNG images, found " + std::to_string(unreadable_total) +
                  " unreadable: " + names_list(unreadable, unreadable_total) + " (--skip-missing imports the rest)");
    throw InputError(p);
  }
  if (im.kept.empty())
    throw InputError(path, 0, cam_field, "expected at least one " + o.camera + " image, found none that can be read");
  if (missing_total)
    report.notes.push_back("skipped " + std::to_string(missing_total) +
                           " rows whose image is missing: " + names_list(missing, missing_total));
  if (unreadable_total)
    report.notes.push_back("skipped " + std::to_string(unreadable_total) +
                           " rows whose image is unreadable: " + names_list(unreadable, unreadable_total));

  const ImageHeader first = im.headers.front();
  std::vector<std::string> differ;
  std::size_t differ_total = 0;
  for (std::size_t i = 1; i < im.kept.size(); ++i) {
    const ImageHeader& h = im.headers[i];
    if (h.kind == first.kind && h.width == first.width && h.height == first.height) continue;
    if (differ.size() < 5)
      differ.push_back(im.kept[i].path_as_written + " (" + std::to_string(h.width) + "x" + std::to_string(h.height) +
                       " " + to_string(h.kind) + ", line " + std::to_string(im.kept[i].line) + ")");
    ++differ_total;
  }
  if (differ_total)
    throw InputError(path, 0, cam_field,
                     "expected every image " + std::to_string(first.width) + "x" + std::to_string(first.height) + " " +
                         to_string(first.kind) + " like the first (" + im.kept.front().path_as_written + "), found " +
                         std::to_string(differ_total) + " that differ: " + names_list(differ, differ_total));
  return im;
}

// The frame times: from the image names, else row / --fps (reported); fills the report's rates.
// `time_problem` receives why the names did not serve (empty when they did).
std::vector<double> frame_times(const std::vector<LogRow>& kept, const UdacityOptions& o, ImportReport& report,
                                std::string& time_problem, double& first_name_s) {
  std::vector<long long> name_ms(kept.size());
  time_problem.clear();
  for (std::size_t i = 0; i < kept.size() && time_problem.empty(); ++i) {
    auto t = udacity_name_time_ms(kept[i].path_as_written);
    if (!t)
      time_problem = "'" + basename_of(kept[i].path_as_written) + "' (line " + std::to_string(kept[i].line) +
                     ") has no timestamp in its name";
    else if (i > 0 && !(*t > name_ms[i - 1]))
      time_problem = "the names' times do not increase at line " + std::to_string(kept[i].line) + " ('" +
                     basename_of(kept[i].path_as_written) + "' after '" + basename_of(kept[i - 1].path_as_written) +
                     "')";
    else
      name_ms[i] = *t;
  }
  std::vector<double> times(kept.size());
  if (time_problem.empty()) {
    first_name_s = static_cast<double>(name_ms[0]) / 1000.0;
    for (std::size_t i = 0; i < kept.size(); ++i) times[i] = static_cast<double>(name_ms[i] - name_ms[0]) / 1000.0;
    report.conversions.push_back("time: from the image names (" + basename_of(kept.front().path_as_written) +
                                 " = t 0); t = name time - first name time");
  } else {
    for (std::size_t i = 0; i < kept.size(); ++i) times[i] = static_cast<double>(kept[i].ordinal) / o.fallback_fps;
    report.notes.push_back("frame times: " + time_problem + ", so t = row / " + shortest(o.fallback_fps) +
                           " fps (--fps)");
    report.conversions.push_back("time: t = data row / " + shortest(o.fallback_fps) + " fps (fallback)");
  }
  std::vector<double> steps;
  for (std::size_t i = 1; i < times.size(); ++i)  // from the integer ms when the names gave them: exact steps
    steps.push_back(time_problem.empty() ? static_cast<double>(name_ms[i] - name_ms[i - 1]) / 1000.0
                                         : times[i] - times[i - 1]);
  report.rate_hz =
      times.size() > 1 ? static_cast<double>(times.size() - 1) / (times.back() - times.front()) : o.fallback_fps;
  if (!steps.empty()) {
    auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
    std::nth_element(steps.begin(), mid, steps.end());
    report.median_interval_s = *mid;
  }
  report.drive_rate_hz = report.median_interval_s > 0 ? 1.0 / report.median_interval_s : o.fallback_fps;
  return times;
}

// The steps between consecutive frames longer than `limit` seconds: (index of the frame after, length).
std::vector<std::pair<std::size_t, double>> gaps_longer_than(const std::vector<double>& times, double limit) {
  std::vector<std::pair<std::size_t, double>> gaps;
  for (std::size_t i = 1; i < times.size(); ++i)
    if (times[i] - times[i - 1] > limit) gaps.emplace_back(i, times[i] - times[i - 1]);
  return gaps;
}

// Writes the drive of frames [begin, end) into `out` (drive.json, frames.csv, the frames
// hard-linked or copied), its times from its first frame; returns how many were linked.
long write_drive(const Images& im, const std::vector<double>& times, std::size_t begin, std::size_t end,
                 const fs::path& out, const std::string& time_problem, double first_name_s, const UdacityOptions& o,
                 const ImportReport& report) {
  const ImageHeader& first = im.headers.front();
  DriveMeta meta;
  meta.name = folder_name_of(out);
  meta.track = o.track;
  meta.source = "udacity " + o.log.string();
  meta.fps = report.drive_rate_hz;
  meta.width = first.width;
  meta.height = first.height;
  meta.frames = first.kind;
  std::error_code ec;
  meta.extra["import"] = {
      {"from", "udacity"},
      {"log", fs::absolute(o.log, ec).lexically_normal().string()},
      {"camera", o.camera},
      {"steering_scale_deg", o.steering_scale_deg},
      {"frame_times", time_problem.empty() ? "image names" : "row / " + shortest(o.fallback_fps) + " fps"},
      {"rows_read", report.rows_read},
      {"rows_rejected", report.rejected.total()}};
  // The names are the recording machine's wall clock, in a zone they do not say.
  if (time_problem.empty())
    meta.extra["clock"] = to_json(make_clock(first_name_s + times[begin], "local", "the Udacity image names"));
  if (end - begin < im.kept.size()) {
    meta.extra["import"]["first_row_line"] = im.kept[begin].line;
    meta.extra["import"]["log_time_offset_s"] = times[begin];
  }
  DriveWriter writer(out, meta, o.force);  // --force never deletes labels (drive_writer.hpp)
  writer.set_recovery_column(false);
  long linked = 0;
  for (std::size_t i = begin; i < end; ++i) {
    FrameRow row;
    row.t = times[i] - times[begin];
    row.steering = im.kept[i].steering * o.steering_scale_deg;
    row.speed = im.kept[i].speed_mph * kMphToMps;
    writer.add_frame_file(row, im.kept[i].image);
    fs::path dest = out / "frames" / (frame_file_stem(static_cast<long>(i - begin)) + "." + to_string(first.kind));
    linked += fs::equivalent(dest, im.kept[i].image, ec);
  }
  writer.finish();
  return linked;
}

}  // namespace

ImportReport import_udacity(const UdacityOptions& o) {
  ImportReport report;
  report.importer = "udacity";
  report.input = o.log.string();
  report.drive = o.out.string();
  check_options(o);
  const std::string expected =
      "rows 'center,left,right,steering,throttle,brake,speed' (fields separated by ',' or ', ')";
  TableReader in(o.log.string());
  start_table(in, expected);
  const LogLayout layout = read_layout(in, o, o.log.string());
  const fs::path log_dir = o.log.has_parent_path() ? o.log.parent_path() : fs::path(".");
  std::vector<LogRow> log_rows = read_log_rows(in, layout, o, report);
  const Images im = check_images(log_rows, layout, o, log_dir, report);
  std::string time_problem;
  double first_name_s = 0;
  const std::vector<double> times = frame_times(im.kept, o, report, time_problem, first_name_s);
  // Pauses in the recording: reported, and with --split-gaps the drive is cut there.
  const double gap_limit = kGapInMedianSteps * report.median_interval_s;
  const auto gaps =
      report.median_interval_s > 0 ? gaps_longer_than(times, gap_limit) : std::vector<std::pair<std::size_t, double>>{};
  if (!gaps.empty()) {
    std::string list;
    for (std::size_t k = 0; k < gaps.size() && k < 8; ++k)
      list +=
          (k ? ", " : "") + fixed(gaps[k].second, 1) + " s before line " + std::to_string(im.kept[gaps[k].first].line);
    if (gaps.size() > 8) list += ", ...";
    report.notes.push_back(std::to_string(gaps.size()) + (gaps.size() == 1 ? " gap" : " gaps") + " longer than " +
                           shortest(kGapInMedianSteps) + " frame steps (" + fixed(gap_limit, 3) + " s): " + list +
                           (o.split_gaps_s > 0 ? "" : "; --split-gaps S makes one drive per continuous stretch"));
  }
  std::vector<std::size_t> cuts = {0};
  if (o.split_gaps_s > 0)
    for (const auto& [at, length] : gaps_longer_than(times, o.split_gaps_s)) cuts.push_back(at);
  cuts.push_back(im.kept.size());
  long linked = 0;
  if (cuts.size() == 2) {
    linked = write_drive(im, times, 0, im.kept.size(), o.out, time_problem, first_name_s, o, report);
  } else {
    std::string parts;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      const fs::path out = o.out.string() + "-" + std::to_string(k + 1);
      linked += write_drive(im, times, cuts[k], cuts[k + 1], out, time_problem, first_name_s, o, report);
      parts += (k ? ", " : "") + out.string() + " (" + std::to_string(cuts[k + 1] - cuts[k]) + " frames)";
    }
    report.notes.push_back("--split-gaps " + shortest(o.split_gaps_s) + ": " + std::to_string(cuts.size() - 1) +
                           " drives: " + parts);
    report.drive = o.out.string() + "-1 .. -" + std::to_string(cuts.size() - 1);
  }
  report.written = static_cast<long>(im.kept.size());

  const ImageHeader& first = im.headers.front();
  report.conversions.insert(
      report.conversions.begin(),
      {std::string(layout.has_header ? "header found" : "no header: columns by position") + "; the " + o.camera +
           " camera",
       "steering: s * " + shortest(o.steering_scale_deg) +
           " = road-wheel degrees; the simulator's positive steering is to the right, as in gazedrop" +
           (o.steering_scale_deg < 0 ? " (a negative --steering-scale flips it)" : " (sign kept)"),
       "speed: mph * 0.44704 = m/s"});
  report.conversions.push_back("frames: " + std::to_string(im.kept.size()) + " " + to_string(first.kind) + " " +
                               std::to_string(first.width) + "x" + std::to_string(first.height) + ", " +
                               std::to_string(linked) + " hard-linked, " +
                               std::to_string(static_cast<long>(im.kept.size()) - linked) + " copied");
  if (im.fell_back)
    report.conversions.push_back("paths: " + std::to_string(im.fell_back) +
                                 " found as <logdir>/IMG/<basename> (foreign or moved absolute paths)");
  return report;
}

}  // namespace gd
