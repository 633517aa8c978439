#include "core/import/dreyeve_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/drive/drive_writer.hpp"
#include "core/drive/video_index.hpp"
#include "core/import/data_rows.hpp"
#include "core/import/gaze_import.hpp"
#include "core/import/text_table.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

constexpr double kGarminFps = 25;   // DR(eye)VE's README: 7500 rows = 5 min at 25 Hz
constexpr int kGazeMapDivisor = 4;  // maps are smooth: a quarter of the frame's side is plenty

struct CourseRows {
  std::vector<double> speed_ms, course_deg;
  long positions = 0;  // rows with a latitude and longitude
  long missing_course = 0;
};

// NaN courses filled linearly between the known ones around them, the shorter way across north
// (first and last known values held at the ends).
void fill_missing_course(std::vector<double>& c) {
  std::vector<std::size_t> known;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (!std::isnan(c[i])) known.push_back(i);
  if (known.empty()) return;
  for (std::size_t i = 0; i < known.front(); ++i) c[i] = c[known.front()];
  for (std::size_t i = known.back() + 1; i < c.size(); ++i) c[i] = c[known.back()];
  for (std::size_t k = 1; k < known.size(); ++k) {
    const std::size_t a = known[k - 1], b = known[k];
    double d = c[b] - c[a];
    d -= 360 * std::round(d / 360);
    for (std::size_t i = a + 1; i < b; ++i)
      c[i] = std::fmod(c[a] + d * static_cast<double>(i - a) / static_cast<double>(b - a) + 360, 360);
  }
}

CourseRows read_speed_course(const fs::path& file, ImportReport& report) {
  const std::string path = file.string();
  TableReader in(path, {.whitespace = true});
  start_table(in, "rows 'frame speed course [lat lon]' (tab-separated, no header)");
  CourseRows c;
  DataRows data(in, {.count = 3, .exact = false, .first_never_truncated = true}, report, true);
  long expect_frame = -1;
  while (data.next()) {
    if (data.first()) data.reserve(c.speed_ms);
    if (!data.fits()) continue;
    auto f = parse_int(data.field(0));
    if (!f || *f < 0) {
      data.error("frame", "expected a frame number, found '" + escape_bytes(data.field(0)) + "'");
      continue;
    }
    if (expect_frame >= 0 && *f != expect_frame) {
      data.error("frame", "expected frame " + std::to_string(expect_frame) + " (one row per frame), found " +
                              std::to_string(*f));
      expect_frame = *f + 1;
      continue;
    }
    expect_frame = *f + 1;
    auto v = data.finite_number(1, "speed", "a speed in km/h");
    // The GPS loses the course now and then (NaN): filled in from the rows around it below.
    std::optional<double> course = parse_double(data.field(2));
    if (course && std::isnan(*course)) {
      ++c.missing_course;
      if (v) c.speed_ms.push_back(*v / 3.6), c.course_deg.push_back(NAN), c.positions += data.row().fields.size() >= 5;
      continue;
    }
    if (!course || !std::isfinite(*course)) course = data.finite_number(2, "course", "a course in degrees from north");
    if (!v || !course) continue;
    if (*v < 0 || *course < 0 || *course > 360) {
      data.error(*v < 0 ? "speed" : "course",
                 *v < 0 ? "expected a speed >= 0 km/h, found " + shortest(*v)
                        : "expected a course from 0 to 360 degrees, found " + shortest(*course));
      continue;
    }
    c.speed_ms.push_back(*v / 3.6);
    c.course_deg.push_back(*course);
    c.positions += data.row().fields.size() >= 5;
  }
  data.throw_if_errors();
  fill_missing_course(c.course_deg);
  if (c.speed_ms.size() < 2)
    throw InputError(path, 0, "", "expected at least 2 rows, found " + std::to_string(c.speed_ms.size()));
  return c;
}

// Each saliency frame, gray, a quarter of its side, as gaze_maps/NNNNNN.png. Returns the count.
long write_saliency_maps(const fs::path& video, const fs::path& dir, long frames,
                         const std::function<void(long, long)>& progress) {
  cv::VideoCapture cap;
  if (!cap.open(video.string(), cv::CAP_FFMPEG) || !cap.isOpened())
    throw InputError(video.string(), 0, "", "cannot open the video (OpenCV's FFmpeg backend does not read it)");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string() + ": cannot create the folder: " + ec.message());
  cv::Mat f, gray, small;
  long n = 0;
  while (n < frames && cap.read(f)) {
    if (f.channels() == 3)
      cv::cvtColor(f, gray, cv::COLOR_BGR2GRAY);
    else
      gray = f;
    cv::resize(gray, small,
               cv::Size(std::max(1, gray.cols / kGazeMapDivisor), std::max(1, gray.rows / kGazeMapDivisor)), 0, 0,
               cv::INTER_AREA);
    std::vector<uchar> png;
    cv::imencode(".png", small, png);
    atomic_write_file(dir / (frame_file_stem(n) + ".png"),
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    ++n;
    if (progress && n % 100 == 0) progress(n, frames);
  }
  return n;
}

}  // namespace

std::vector<double> steering_from_course(const std::vector<double>& course_deg, const std::vector<double>& speed_ms,
                                         double fps, double wheelbase_m, int half) {
  const std::size_t n = course_deg.size();
  std::vector<double> psi(n);  // unwrapped, radians
  for (std::size_t i = 0; i < n; ++i) {
    double d = i ? course_deg[i] - course_deg[i - 1] : 0;
    d -= 360 * std::round(d / 360);  // across north: 359 -> 1 is +2
    psi[i] = (i ? psi[i - 1] : course_deg[0] * std::numbers::pi / 180) + d * std::numbers::pi / 180;
  }
  std::vector<double> out(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i >= static_cast<std::size_t>(half) ? i - static_cast<std::size_t>(half) : 0;
    const std::size_t b = std::min(n - 1, i + static_cast<std::size_t>(half));
    if (b <= a || speed_ms[i] < 2) continue;
    const double yaw_rate = (psi[b] - psi[a]) * fps / static_cast<double>(b - a);
    out[i] = std::atan(wheelbase_m * yaw_rate / speed_ms[i]) * 180 / std::numbers::pi;
  }
  return out;
}

ImportReport import_dreyeve_drive(const DreyeveDriveOptions& o, const std::function<void(long, long)>& progress) {
  if (!(std::isfinite(o.wheelbase_m) && o.wheelbase_m > 0.5 && o.wheelbase_m < 20))
    throw InputError("", 0, "--wheelbase", "expected metres from 0.5 to 20, found " + shortest(o.wheelbase_m));
  std::error_code ec;
  if (!fs::is_directory(o.run_dir, ec))
    throw InputError(o.run_dir.string(), 0, "", "expected a DR(eye)VE run folder (e.g. DREYEVE_DATA/01), found none");
  const fs::path course_file = o.run_dir / "speed_course_coord.txt", etg_file = o.run_dir / "etg_samples.txt",
                 garmin = o.run_dir / "video_garmin.avi", saliency = o.run_dir / "video_saliency.avi";
  ImportReport report;
  report.importer = "dreyeve-drive";
  report.input = o.run_dir.string();
  report.drive = o.out.string();
  const CourseRows c = read_speed_course(course_file, report);
  long n = static_cast<long>(c.speed_ms.size());
  const bool video = fs::is_regular_file(garmin, ec);
  std::optional<VideoIndex> ix;
  if (video) {
    ix = build_video_index(garmin, progress);
    if (ix->frame_count() != n)
      report.notes.push_back("video_garmin.avi has " + std::to_string(ix->frame_count()) + " frames and " +
                             course_file.filename().string() + " " + std::to_string(n) + " rows: the first " +
                             std::to_string(std::min(n, ix->frame_count())) + " of each are imported");
    n = std::min(n, ix->frame_count());
  }
  const std::vector<double> steer = steering_from_course(c.course_deg, c.speed_ms, kGarminFps, o.wheelbase_m, 12);

  DriveMeta meta;
  meta.name = folder_name_of(o.out);
  meta.track = o.track;
  meta.source = "dreyeve " + o.run_dir.lexically_normal().filename().string();
  meta.fps = kGarminFps;
  meta.frames = video ? FrameKind::video : FrameKind::none;
  meta.width = video ? ix->width : 960;  // without the roof camera, the frame is the glasses' view
  meta.height = video ? ix->height : 720;
  meta.extra["import"] = {{"from", "dreyeve"},
                          {"run", fs::absolute(o.run_dir, ec).lexically_normal().string()},
                          {"steering_original",
                           "none recorded: derived from the course, atan(wheelbase * yaw rate / "
                           "speed), yaw rate over +-0.5 s"},
                          {"wheelbase_m", o.wheelbase_m},
                          {"frame", video ? "the roof camera (video_garmin.avi)" : "the eye-tracking glasses' view"}};
  DriveWriter writer(o.out, meta, o.force);
  writer.set_recovery_column(false);
  if (video) writer.set_video_file(garmin, "video.avi");
  for (long i = 0; i < n; ++i) {
    FrameRow r;
    r.t = static_cast<double>(i) / kGarminFps;
    r.steering = steer[static_cast<std::size_t>(i)];
    r.speed = c.speed_ms[static_cast<std::size_t>(i)];
    writer.add_frame_row(r);
  }
  long maps = 0;
  if (video && fs::is_regular_file(saliency, ec))
    maps = write_saliency_maps(saliency, o.out / "gaze_maps", n, progress);
  writer.finish();
  report.written = 0;  // gaze samples: set below when etg_samples.txt is imported
  report.frames_written = n;
  report.rate_hz = kGarminFps;
  report.drive_rate_hz = kGarminFps;
  report.median_interval_s = 1 / kGarminFps;
  if (video) save_video_index(o.out / "video.avi", o.out / ".gazedrop", *ix);  // the drive's copy

  report.conversions.push_back(
      video ? "frames: video_garmin.avi (" + std::to_string(n) + " frames, " + std::to_string(meta.width) + "x" +
                  std::to_string(meta.height) + "), linked into the drive as video.avi, t = frame / 25"
            : "frames: none (no video_garmin.avi); one row per frame of the roof camera, t = frame / 25; the "
              "drive's frame is the glasses' 960x720 view, where etg_samples.txt's X, Y are");
  report.conversions.push_back(
      "steering: none recorded; derived from the course, atan(" + shortest(o.wheelbase_m) +
      " m * yaw rate / speed) in road-wheel degrees, positive right, the yaw rate over +-0.5 s (the course is in whole "
      "degrees: about 0.1 deg of steering resolution at 100 km/h); 0 below 2 m/s");
  if (c.missing_course > 0)
    report.notes.push_back(std::to_string(c.missing_course) +
                           " rows have no course (NaN): filled in linearly from the rows around them");
  report.conversions.push_back("speed: km/h / 3.6 = m/s; " + std::to_string(c.positions) +
                               " rows with a GPS position (not imported)");
  if (video) {
    if (maps > 0)
      report.conversions.push_back(
          "gaze: video_saliency.avi, the fixations projected on the roof camera's frames, as " + std::to_string(maps) +
          " gaze maps (gaze_maps/, a quarter of the frame's side)");
    else
      report.notes.push_back(
          "no video_saliency.avi: the drive has no gaze (etg_samples.txt's X, Y are in the glasses' "
          "video, not in the roof camera's frames)");
    if (fs::is_regular_file(etg_file, ec))
      report.notes.push_back(
          "etg_samples.txt not imported: its X, Y are pixels of the glasses' video and cannot be "
          "placed in the roof camera's frames");
  } else if (fs::is_regular_file(etg_file, ec)) {
    GazeImportOptions g;
    g.format = GazeFormat::dreyeve;
    g.file = etg_file;
    g.drive = o.out;
    g.alignment.align = GazeAlign::index;
    const ImportReport gr = import_gaze(g);
    report.rows_read = gr.rows_read;
    report.written = gr.written;
    report.invalid = gr.invalid;
    report.valid = gr.valid;
    report.alignment = gr.alignment;
    report.pairing = gr.pairing;
    report.overlap = gr.overlap;
    for (const auto& s : gr.conversions) report.conversions.push_back("gaze " + s);
    report.conversions.push_back("gaze: etg_samples.txt, " + std::to_string(gr.written) + " samples (" +
                                 std::to_string(gr.valid) + " valid), aligned by frame_gar");
  }
  const fs::path mean_gt = o.run_dir / "mean_gt.png";
  if (fs::is_regular_file(mean_gt, ec))
    report.notes.push_back("mean_gt.png (the run's mean fixation map) is not a frame's gaze: not imported");
  return report;
}

}  // namespace gd
