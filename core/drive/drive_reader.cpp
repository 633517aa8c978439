// Strict reading of a drive folder: every problem is collected with file, line and field, and the
// drive is refused only after all files were checked.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <opencv2/videoio.hpp>
#include <optional>
#include <set>

#include "core/drive/drive.hpp"
#include "core/drive/frame_cache.hpp"
#include "core/drive/video_frames.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/json_file.hpp"

namespace gd {

namespace fs = std::filesystem;

class DriveReader {
 public:
  DriveReader(Drive& d, Problems& p, BadFrames bad) : d_(d), p_(p), keep_(bad == BadFrames::keep) {}

  void read_drive_json();
  void read_frames_csv(bool check_count);
  void scan_frames_folder();
  void check_video();
  void read_gaze_csv();
  void scan_gaze_maps();

 private:
  std::optional<CsvFile> read_table(const fs::path& path, const std::string& expected_header);
  void wrong_header(const std::string& file, const CsvRow& header, const std::string& expected);
  // A problem of one frame: an error, or with BadFrames::keep a warning and the frame marked bad.
  void frame_problem(long frame, const std::string& file, long line, const std::string& field,
                     const std::string& message);
  // A problem that BadFrames::keep makes a warning (extra files that no frame reads).
  void lenient_problem(const std::string& file, const std::string& message);
  void fill_placeholder_times(const std::vector<char>& t_ok);
  Drive& d_;
  Problems& p_;
  bool keep_;

 public:
  // Rows of frames.csv after the header; -1 when it could not be read. drive.json's frame_count is
  // a claim: nothing is sized by it until frames.csv agrees.
  long rows_read_ = -1;
  bool count_agrees() const { return rows_read_ == d_.meta_.frame_count; }
};

void DriveReader::read_drive_json() {
  fs::path path = d_.dir_ / "drive.json";
  JsonFile f = JsonFile::read(path, p_);
  if (!f.ok()) return;
  const std::string format = f.string_field("format", true);
  if (!format.empty() && format != "gazedrop-drive/1")
    p_.error(f.path(), f.line_of("format"), "format", "expected 'gazedrop-drive/1', found '" + format + "'");
  DriveMeta& m = d_.meta_;
  m.name = f.string_field("name", true);
  m.track = f.string_field("track", true);
  m.source = f.string_field("source", true);
  m.fps = f.number_field("fps", true, 0.0, false, 0, max_fps);
  m.frame_count = static_cast<long>(f.integer_field("frame_count", true, 0, max_frame_count));
  m.width = static_cast<int>(f.integer_field("width", true, 1, max_image_side));
  m.height = static_cast<int>(f.integer_field("height", true, 1, max_image_side));
  std::string frames = f.string_field("frames", true);
  if (frames == "png")
    m.frames = FrameKind::png;
  else if (frames == "jpg")
    m.frames = FrameKind::jpg;
  else if (frames == "video")
    m.frames = FrameKind::video;
  else if (frames == "none")
    m.frames = FrameKind::none;
  else if (!frames.empty())
    p_.error(f.path(), f.line_of("frames"), "frames",
             "expected 'png', 'jpg', 'video' or 'none', found '" + frames + "'");
  if (m.frames == FrameKind::video) {
    m.video = f.string_field("video", true);
    // Relative and inside the drive: a drive folder moves as a whole, and a path out of it could
    // name any file of the machine.
    const fs::path v(m.video);
    bool inside = !m.video.empty() && v.is_relative();
    for (const auto& part : v.lexically_normal()) inside = inside && part != "..";
    if (!inside)
      p_.error(f.path(), f.line_of("video"), "video",
               "expected the video's file name, relative to the drive folder and inside it, found '" + m.video + "'");
  } else if (f.json().contains("video")) {
    p_.warning(f.path(), f.line_of("video"), "video", "ignored: frames is '" + frames + "', not 'video'");
  }
  m.steering_unit = f.string_field("steering_unit", true);
  if (!m.steering_unit.empty() && m.steering_unit != "deg")
    p_.error(f.path(), f.line_of("steering_unit"), "steering_unit",
             "expected 'deg' (importers convert other units), found '" + m.steering_unit + "'");
  if (f.json().contains("gaze")) {
    const auto& g = f.json()["gaze"];
    if (!g.is_object()) {
      p_.error(f.path(), f.line_of("gaze"), "gaze", "expected an object, found " + json_type_name(g));
    } else {
      GazeInfo gi;
      if (g.contains("rate_hz")) {
        const auto& r = g["rate_hz"];
        if (r.is_number() && r.get<double>() >= 0 && r.get<double>() <= max_gaze_rate_hz)
          gi.rate_hz = r.get<double>();
        else
          p_.error(f.path(), f.line_of("rate_hz"), "gaze.rate_hz",
                   "expected a number from 0 to " + shortest(max_gaze_rate_hz) + ", found " + r.dump());
      }
      if (g.contains("device")) {
        if (g["device"].is_string())
          gi.device = g["device"].get<std::string>();
        else
          p_.error(f.path(), f.line_of("device"), "gaze.device", "expected a string, found " + g["device"].dump());
      }
      if (g.contains("pairing")) {
        std::string pairing = g["pairing"].is_string() ? g["pairing"].get<std::string>() : g["pairing"].dump();
        if (pairing == "recorded" || pairing == "synthetic")
          gi.pairing = pairing;
        else
          p_.error(f.path(), f.line_of("pairing"), "gaze.pairing",
                   "expected 'recorded' or 'synthetic', found " + g["pairing"].dump());
      }
      m.gaze = gi;
    }
  }
  static const std::set<std::string> known = {"format", "name",   "track",         "fps",    "frame_count", "width",
                                              "height", "frames", "steering_unit", "source", "gaze",        "video"};
  for (auto it = f.json().begin(); it != f.json().end(); ++it)
    if (!known.count(it.key())) m.extra[it.key()] = it.value();
}

static const char* kFramesHeader[] = {"frame", "t", "steering", "speed", "overtake_button", "recovery"};

// A table with a header row; nothing (and a problem recorded) when it cannot be read or is empty.
std::optional<CsvFile> DriveReader::read_table(const fs::path& path, const std::string& expected_header) {
  std::optional<CsvFile> csv;
  try {
    csv.emplace(CsvFile::read(path));
  } catch (const InputError& e) {
    p_.append(e.problems());
    return std::nullopt;
  }
  if (csv->rows().empty()) {
    p_.error(csv->path(), 1, "header", "expected '" + expected_header + "', found an empty file");
    return std::nullopt;
  }
  return csv;
}

void DriveReader::frame_problem(long frame, const std::string& file, long line, const std::string& field,
                                const std::string& message) {
  if (!keep_) {
    p_.error(file, line, field, message);
    return;
  }
  p_.warning(file, line, field, message);
  // Kept as the frame's error: what is wrong with it, whatever the drive's warnings say.
  d_.bad_.emplace(frame,
                  Problem{Severity::error, file, line, escape_bytes(field, false), escape_bytes(message, false)});
}

void DriveReader::lenient_problem(const std::string& file, const std::string& message) {
  if (keep_)
    p_.warning(file, 0, "", message);
  else
    p_.error(file, 0, "", message);
}

// A bad row's time is unknown: it gets one evenly between its good neighbours (or a frame interval
// beyond the last good one), so that times still increase and seeking by time still works.
void DriveReader::fill_placeholder_times(const std::vector<char>& t_ok) {
  auto& rows = d_.rows_;
  const double dt = d_.meta_.fps > 0 ? 1.0 / d_.meta_.fps : 0.1;
  const long n = static_cast<long>(rows.size());
  long prev = -1;  // the last row with a good time
  for (long i = 0; i < n; ++i) {
    if (t_ok[static_cast<std::size_t>(i)]) {
      prev = i;
      continue;
    }
    long next = i + 1;
    while (next < n && !t_ok[static_cast<std::size_t>(next)]) ++next;
    const auto t = [&](long k) { return rows[static_cast<std::size_t>(k)].t; };
    if (prev >= 0 && next < n)
      rows[static_cast<std::size_t>(i)].t =
          t(prev) + (t(next) - t(prev)) * static_cast<double>(i - prev) / static_cast<double>(next - prev);
    else if (prev >= 0)
      rows[static_cast<std::size_t>(i)].t = t(prev) + dt * static_cast<double>(i - prev);
    else if (next < n)
      rows[static_cast<std::size_t>(i)].t = t(next) - dt * static_cast<double>(next - i);
    else
      rows[static_cast<std::size_t>(i)].t = dt * static_cast<double>(i);
  }
}

void DriveReader::wrong_header(const std::string& file, const CsvRow& header, const std::string& expected) {
  std::string found;
  for (auto h : header.fields) found += (found.empty() ? "" : ",") + std::string(h);
  p_.error(file, header.line, "header", "expected '" + expected + "', found '" + found + "'");
}

void DriveReader::read_frames_csv(bool check_count) {
  const char* expected = "frame,t,steering,speed,overtake_button[,recovery]";
  std::optional<CsvFile> csv = read_table(d_.dir_ / "frames.csv", expected);
  if (!csv) return;
  const std::string file = csv->path();
  const auto& rows = csv->rows();
  const auto& header = rows[0].fields;
  bool header_ok = header.size() == 5 || header.size() == 6;
  for (std::size_t i = 0; header_ok && i < header.size(); ++i) header_ok = header[i] == kFramesHeader[i];
  if (!header_ok) {
    wrong_header(file, rows[0], expected);
    return;
  }
  const std::size_t ncol = header.size();
  d_.has_recovery_column_ = ncol == 6;
  // A row's frame number is its position. A wrong number is reported once: the rows that continue
  // its numbering (a duplicated or skipped row shifts all later ones) are not reported again.
  // The previous row's number; LLONG_MIN when it had none (a plain value: GCC 12 sees the payload of
  // an optional<long long> as maybe uninitialised here).
  constexpr long long kNone = std::numeric_limits<long long>::min();
  long long previous = kNone;
  double last_t = -INFINITY;
  std::vector<char> t_ok;  // per kept row: its time was read and increases
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const CsvRow& row = rows[r];
    const long long position = static_cast<long long>(r) - 1;
    const long frame_no = static_cast<long>(position);
    const std::size_t problems_before = p_.error_count() + p_.warning_count();
    if (row.fields.size() != ncol) {
      frame_problem(frame_no, file, row.line, "",
                    "expected " + std::to_string(ncol) + " fields, found " + std::to_string(row.fields.size()) +
                        (r + 1 == rows.size() ? " (truncated last row?)" : ""));
      previous = kNone;
      if (keep_) {  // a placeholder keeps the later rows' frame numbers
        FrameRow placeholder;
        placeholder.placeholder = true;
        d_.rows_.push_back(placeholder);
        t_ok.push_back(0);
      }
      continue;
    }
    FrameRow fr;
    auto frame = parse_int(row.fields[0]);
    if (!frame) {
      frame_problem(frame_no, file, row.line, "frame",
                    "expected a frame number, found " + describe_field(row.fields[0]));
    } else if (*frame != position) {
      const bool continues =
          previous != kNone && previous < std::numeric_limits<long long>::max() && *frame == previous + 1;
      if (!continues)
        frame_problem(frame_no, file, row.line, "frame",
                      "expected " + std::to_string(position) + " (frames are numbered 0..N-1 in order), found " +
                          std::to_string(*frame));
    }
    previous = frame ? *frame : kNone;
    auto number = [&](std::size_t col, const char* name, double& out) {
      auto v = parse_double(row.fields[col]);
      if (!v || !std::isfinite(*v)) {
        frame_problem(frame_no, file, row.line, name,
                      "expected a finite number, found " + describe_field(row.fields[col]));
        return false;
      }
      out = *v;
      return true;
    };
    auto flag = [&](std::size_t col, const char* name, bool& out) {
      auto v = parse_int(row.fields[col]);
      if (!v || (*v != 0 && *v != 1)) {
        frame_problem(frame_no, file, row.line, name, "expected 0 or 1, found " + describe_field(row.fields[col]));
        return;
      }
      out = *v == 1;
    };
    bool time_ok = false;
    if (number(1, "t", fr.t)) {
      // A time that does not increase is the bad one: the next rows are compared with the last good.
      if (!(fr.t > last_t))
        frame_problem(frame_no, file, row.line, "t",
                      "expected a time after " + shortest(last_t) + " s (times increase), found " +
                          describe_field(row.fields[1]));
      else
        time_ok = true;
      if (time_ok) last_t = fr.t;
    }
    number(2, "steering", fr.steering);
    if (number(3, "speed", fr.speed) && fr.speed < 0)
      frame_problem(frame_no, file, row.line, "speed",
                    "expected a speed >= 0 m/s, found " + describe_field(row.fields[3]));
    flag(4, "overtake_button", fr.overtake_button);
    if (ncol == 6) flag(5, "recovery", fr.recovery);
    fr.placeholder = keep_ && p_.error_count() + p_.warning_count() > problems_before;
    t_ok.push_back(time_ok);
    d_.rows_.push_back(fr);
  }
  if (keep_) fill_placeholder_times(t_ok);
  long n = static_cast<long>(rows.size()) - 1;
  rows_read_ = n;
  if (check_count) {
    if (n != d_.meta_.frame_count)
      p_.error(file, 0, "",
               "expected " + std::to_string(d_.meta_.frame_count) + " rows (drive.json frame_count), found " +
                   std::to_string(n));
  }
  if (csv->last_line_unterminated() && !p_.has_errors())
    p_.warning(file, rows.back().line, "", "the last line has no newline (was the file cut short?)");
}

// Parses "000042.png" -> 42 and "png"; false for other names.
static bool parse_frame_name(const std::string& name, long& index, std::string& ext) {
  auto dot = name.find('.');
  if (dot == std::string::npos || dot < 6) return false;
  for (std::size_t i = 0; i < dot; ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  // Too many digits for a long (no drive has that many frames) is not a frame name, not a crash.
  auto [end, ec] = std::from_chars(name.data(), name.data() + dot, index);
  if (ec != std::errc() || end != name.data() + dot) return false;
  ext = name.substr(dot + 1);
  return true;
}

static std::string first_names(const std::vector<long>& frames, const std::string& ext) {
  std::string s;
  for (std::size_t i = 0; i < frames.size() && i < 5; ++i)
    s += (i ? ", " : "") + frame_file_stem(frames[i]) + "." + ext;
  if (frames.size() > 5) s += ", ...";
  return s;
}

void DriveReader::scan_frames_folder() {
  const DriveMeta& m = d_.meta_;
  fs::path dir = d_.dir_ / "frames";
  if (m.frames == FrameKind::none) return;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    p_.error(dir.string(), 0, "",
             std::string("expected a folder of .") + to_string(m.frames) + " frames (drive.json frames), found none");
    return;
  }
  const std::string want = to_string(m.frames);
  const long n = m.frame_count;
  std::vector<bool> present(static_cast<std::size_t>(std::max(0L, n)), false);
  std::vector<long> extra, wrong_kind, not_regular;
  std::string wrong_ext;
  long ignored = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    std::string name = entry.path().filename().string();
    long index = 0;
    std::string ext;
    if (!parse_frame_name(name, index, ext)) {
      ++ignored;
      continue;
    }
    if (ext != want) {
      wrong_kind.push_back(index);
      wrong_ext = ext;
      continue;
    }
    std::error_code kind_ec;
    if (!entry.is_regular_file(kind_ec)) {  // a FIFO or device would block or never end when decoded
      not_regular.push_back(index);
      if (index < n) present[static_cast<std::size_t>(index)] = true;  // reported once, not also as missing
      continue;
    }
    if (index >= n)
      extra.push_back(index);
    else
      present[static_cast<std::size_t>(index)] = true;
  }
  if (ec) p_.error(dir.string(), 0, "", "cannot list the folder: " + ec.message());
  std::vector<long> missing;
  for (long i = 0; i < n; ++i)
    if (!present[static_cast<std::size_t>(i)]) missing.push_back(i);
  std::sort(extra.begin(), extra.end());
  std::sort(wrong_kind.begin(), wrong_kind.end());
  // With BadFrames::keep each missing or unreadable file marks its frame, and one summary is said.
  auto mark = [&](const std::vector<long>& frames, const std::string& what) {
    if (!keep_) return;
    for (long f : frames)
      if (f < n) d_.bad_.emplace(f, Problem{Severity::error, d_.frame_path(f).string(), 0, "", what});
  };
  if (!missing.empty()) {
    lenient_problem(dir.string(), "expected " + std::to_string(n) + " frames (drive.json frame_count), found " +
                                      std::to_string(missing.size()) + " missing: " + first_names(missing, want));
    mark(missing, "missing");
  }
  if (!extra.empty())
    lenient_problem(dir.string(), "expected frames 0.." + std::to_string(n - 1) + ", found " +
                                      std::to_string(extra.size()) + " extra: " + first_names(extra, want));
  if (!wrong_kind.empty())
    lenient_problem(dir.string(), "expected only ." + want + " frames (one kind per drive), found " +
                                      std::to_string(wrong_kind.size()) + " ." + wrong_ext + ": " +
                                      first_names(wrong_kind, wrong_ext));
  std::sort(not_regular.begin(), not_regular.end());
  if (!not_regular.empty()) {
    lenient_problem(dir.string(), "expected regular files, found " + std::to_string(not_regular.size()) +
                                      " that are not (a FIFO, device or folder): " + first_names(not_regular, want));
    mark(not_regular, "not a regular file (a FIFO, device or folder)");
  }
  if (ignored > 0) p_.warning(dir.string(), 0, "", std::to_string(ignored) + " files that are not frames were ignored");
}

// The video must be there and open; its exact frame count is known once it is indexed (at import,
// or on first use), and then checked against the rows here.
void DriveReader::check_video() {
  const DriveMeta& m = d_.meta_;
  const fs::path video = d_.dir_ / m.video;
  const std::string file = video.string();
  std::error_code ec;
  auto st = fs::status(video, ec);
  if (ec || !fs::exists(st)) return p_.error(file, 0, "", "video not found (drive.json video)");
  if (!fs::is_regular_file(st)) return p_.error(file, 0, "", "expected a regular file, found a FIFO, device or folder");
  std::optional<VideoIndex> ix = read_cached_video_index(video, d_.dir_ / ".gazedrop");
  int w = 0, h = 0;
  if (ix) {
    w = ix->width, h = ix->height;
  } else {
    cv::VideoCapture cap;
    if (!cap.open(file, cv::CAP_FFMPEG) || !cap.isOpened())
      return p_.error(file, 0, "",
                      "cannot open the video (not a video, or a container or codec that OpenCV's FFmpeg backend "
                      "does not read)");
    w = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
    h = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  }
  if (w != m.width || h != m.height)
    return p_.error(file, 0, "size",
                    "expected " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                        " (drive.json width x height), found " + std::to_string(w) + "x" + std::to_string(h));
  d_.video_ = std::make_shared<DriveVideo>(video, d_.dir_ / ".gazedrop", ix);
  if (!ix) return;
  const long n = m.frame_count, have = ix->frame_count();
  if (have < n) {
    lenient_problem(file, "expected " + std::to_string(n) + " frames (drive.json frame_count), found " +
                              std::to_string(have) + " in the video");
    if (keep_)
      for (long f = have; f < n; ++f)
        d_.bad_.emplace(f, Problem{Severity::error, file, 0, "frame " + std::to_string(f), "beyond the video's end"});
  } else if (have > n) {
    p_.warning(file, 0, "",
               std::to_string(have - n) + " frames after the last row of frames.csv are not part of the drive");
  }
}

void DriveReader::read_gaze_csv() {
  fs::path path = d_.dir_ / "gaze.csv";
  std::error_code ec;
  if (!fs::exists(path, ec)) return;
  std::optional<CsvFile> csv = read_table(path, "t,x,y,valid");
  if (!csv) return;
  const std::string file = csv->path();
  const auto& rows = csv->rows();
  const auto& h = rows[0].fields;
  if (h.size() != 4 || h[0] != "t" || h[1] != "x" || h[2] != "y" || h[3] != "valid") {
    wrong_header(file, rows[0], "t,x,y,valid");
    return;
  }
  double last_t = -INFINITY;
  d_.gaze_.reserve(rows.size());
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const CsvRow& row = rows[r];
    if (row.fields.size() != 4) {
      if (r + 1 == rows.size())
        p_.warning(file, row.line, "",
                   "expected 4 fields, found " + std::to_string(row.fields.size()) + " (truncated last row, skipped)");
      else
        p_.error(file, row.line, "", "expected 4 fields, found " + std::to_string(row.fields.size()));
      continue;
    }
    GazeSample s;
    auto t = parse_double(row.fields[0]);
    if (!t || !std::isfinite(*t)) {
      p_.error(file, row.line, "t", "expected a finite time in s, found " + describe_field(row.fields[0]));
      continue;
    }
    if (*t < last_t) {
      p_.error(file, row.line, "t",
               "expected a time >= " + shortest(last_t) + " s (times do not decrease), found " +
                   describe_field(row.fields[0]));
    }
    last_t = *t;
    s.t = *t;
    auto valid = parse_int(row.fields[3]);
    if (!valid || (*valid != 0 && *valid != 1)) {
      p_.error(file, row.line, "valid", "expected 0 or 1, found " + describe_field(row.fields[3]));
      continue;
    }
    auto x = parse_double(row.fields[1]), y = parse_double(row.fields[2]);
    s.valid = *valid == 1;
    if (s.valid) {
      if (!x || !y || !std::isfinite(*x) || !std::isfinite(*y)) {
        p_.warning(file, row.line, !x || !std::isfinite(*x) ? "x" : "y",
                   "expected a number for a valid sample, found " +
                       describe_field(!x || !std::isfinite(*x) ? row.fields[1] : row.fields[2]) +
                       " (treated as invalid)");
        s.valid = false;
      } else if (*x < 0 || *x > 1 || *y < 0 || *y > 1) {
        p_.warning(file, row.line, (*x < 0 || *x > 1) ? "x" : "y",
                   "expected a value in [0,1], found " +
                       describe_field((*x < 0 || *x > 1) ? row.fields[1] : row.fields[2]) + " (treated as invalid)");
        s.valid = false;
      }
    } else {
      bool x_ok = row.fields[1].empty() || x, y_ok = row.fields[2].empty() || y;
      if (!x_ok || !y_ok)
        p_.warning(file, row.line, !x_ok ? "x" : "y",
                   "expected a number, NaN or empty, found " + describe_field(!x_ok ? row.fields[1] : row.fields[2]));
    }
    s.x = s.valid ? static_cast<float>(*x) : NAN;
    s.y = s.valid ? static_cast<float>(*y) : NAN;
    d_.gaze_.push_back(s);
  }
}

void DriveReader::scan_gaze_maps() {
  fs::path dir = d_.dir_ / "gaze_maps";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const long n = count_agrees() ? d_.meta_.frame_count : std::max(0L, rows_read_);
  d_.gaze_map_frames_.assign(static_cast<std::size_t>(std::max(0L, n)), false);
  long outside = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    long index = 0;
    std::string ext;
    std::error_code kind_ec;
    if (!parse_frame_name(entry.path().filename().string(), index, ext) || ext != "png" ||
        !entry.is_regular_file(kind_ec))
      continue;
    if (index < n)
      d_.gaze_map_frames_[static_cast<std::size_t>(index)] = true;
    else
      ++outside;
  }
  if (outside)
    p_.warning(dir.string(), 0, "", std::to_string(outside) + " gaze maps beyond the last frame were ignored");
  std::size_t have = d_.recorded_gaze_map_count();
  if (have > 0 && have < static_cast<std::size_t>(n))
    p_.warning(dir.string(), 0, "",
               "gaze maps for " + std::to_string(have) + " of " + std::to_string(n) +
                   " frames; the others use gaze.csv when present");
}

Drive Drive::open(const fs::path& dir, Problems& problems, std::size_t cache_bytes) {
  return open(dir, problems, BadFrames::refuse, cache_bytes);
}

Drive Drive::unopened(const fs::path& dir) {
  Drive d;
  d.dir_ = dir;
  d.cache_ = std::make_shared<FrameCache>(0);
  return d;
}

Drive Drive::open(const fs::path& dir, Problems& problems, BadFrames bad, std::size_t cache_bytes) {
  Drive d;
  d.dir_ = dir;
  d.cache_ = std::make_shared<FrameCache>(cache_bytes);
  Problems local;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    local.error(dir.string(), 0, "",
                fs::exists(dir, ec) ? "expected a drive folder, found a file" : "folder not found");
    problems.append(local);
    throw InputError(local);
  }
  DriveReader r(d, local, bad);
  r.read_drive_json();
  bool meta_ok = !local.has_errors();
  r.read_frames_csv(meta_ok);
  if (meta_ok && r.count_agrees()) {
    if (d.is_video())
      r.check_video();
    else
      r.scan_frames_folder();
  }
  r.read_gaze_csv();
  r.scan_gaze_maps();
  problems.append(local);
  if (local.has_errors()) throw InputError(local);
  return d;
}

}  // namespace gd
