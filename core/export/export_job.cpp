#include "core/export/export_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "core/export/export_tables.hpp"
#include "core/util/fs.hpp"

namespace gd {

namespace fs = std::filesystem;

std::optional<ExportWhat> export_what_from_string(const std::string& s) {
  if (s == "overlay") return ExportWhat::overlay;
  if (s == "timeline") return ExportWhat::timeline;
  if (s == "video") return ExportWhat::video;
  if (s == "frames") return ExportWhat::frames;
  if (s == "csv") return ExportWhat::csv;
  return std::nullopt;
}

static std::string six(long f) {
  char b[16];
  std::snprintf(b, sizeof b, "%06ld", f);
  return b;
}

// The frames a written video really holds: its count if the last one decodes, else 0.
static long readable_video_frames(const fs::path& file) {
  // A broken file is the expected answer here, not news for the user's terminal.
  const auto level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  struct Restore {
    cv::utils::logging::LogLevel level;
    ~Restore() { cv::utils::logging::setLogLevel(level); }
  } restore{level};
  cv::VideoCapture cap(file.string(), cv::CAP_OPENCV_MJPEG);
  if (!cap.isOpened()) return 0;
  const long n = std::lround(cap.get(cv::CAP_PROP_FRAME_COUNT));
  cv::Mat last;
  if (n <= 0 || !cap.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(n - 1)) || !cap.read(last) || last.empty())
    return 0;
  return n;
}

static const FramePrediction* known_at(const std::vector<FramePrediction>& v, long f) {
  if (f < 0 || f >= static_cast<long>(v.size())) return nullptr;
  const FramePrediction& p = v[static_cast<std::size_t>(f)];
  return p.known() ? &p : nullptr;
}

static const FramePrediction* prediction(const DriveExportContext& c, long f) { return known_at(c.predictions, f); }

OverlayData overlay_data(const DriveExportContext& c, long frame, FrameGazeStatsCalculator& stats) {
  const Drive& d = *c.drive;
  OverlayData o;
  o.drive = d.folder_name();
  o.frame = frame;
  o.t = d.frames()[static_cast<std::size_t>(frame)].t;
  o.human = d.frames()[static_cast<std::size_t>(frame)].steering;
  o.model = c.model_name;
  o.window_s = c.gaze.window_s;
  // One scale for the whole drive, so that overlays of one drive compare at a glance.
  double max_abs = 0;
  if (c.steering_range > 0)
    o.steering_range = c.steering_range;
  else {
    for (const auto& r : d.frames()) max_abs = std::max(max_abs, std::abs(r.steering));
    o.steering_range = steering_strip_range(max_abs);
  }
  if (d.has_images()) o.image = d.image(frame)->clone();
  o.real_gaze = real_gaze_map(d, frame, d.meta().width, d.meta().height, c.gaze).map;
  if (c.estimated && c.estimated->available())
    if (auto m = c.estimated->map(frame)) o.estimated_gaze = *m;
  o.trail = gaze_points_in_window(d.gaze(), o.t, c.gaze.window_s);
  o.synthetic_gaze = d.meta().gaze && d.meta().gaze->pairing == "synthetic";
  o.steering_origin = steering_origin(d.meta());
  if (const FramePrediction* p = prediction(c, frame)) {
    o.predicted = p->deterministic;
    o.network = p->network == 1 ? "overtake" : "follow";
    if (p->mc_passes > 0) {
      o.mc_mean = p->mc_mean;
      o.mc_var = p->mc_var;
      o.mc_T = p->mc_passes;
    }
  }
  FrameGazeStats g = stats.frame(d, frame, c.estimated);
  if (g.vs_estimated) {
    o.kl = g.vs_estimated->kl;
    o.cc = g.vs_estimated->cc;
  }
  if (g.vs_blob) {
    o.kl_blob = g.vs_blob->kl;
    o.cc_blob = g.vs_blob->cc;
  }
  o.model_b = c.compare_name;
  if (const FramePrediction* p = known_at(c.compare_predictions, frame); p && !c.compare_name.empty()) {
    o.predicted_b = p->deterministic;
    if (p->mc_passes > 0) {
      o.mc_mean_b = p->mc_mean;
      o.mc_var_b = p->mc_var;
    }
  }
  o.overtake = in_segment(c.segments, frame, SegmentKind::overtake);
  o.exclude = in_segment(c.segments, frame, SegmentKind::exclude);
  return o;
}

TimelineData timeline_data(const DriveExportContext& c, FrameRange range, FrameGazeStatsCalculator& stats) {
  const Drive& d = *c.drive;
  TimelineData t;
  t.title = d.folder_name() + "  frames " + std::to_string(range.first) + "-" + std::to_string(range.last) +
            (c.model_name.empty()     ? ""
             : c.compare_name.empty() ? "  model " + c.model_name
                                      : "  A " + c.model_name + " vs B " + c.compare_name);
  t.model_a = c.model_name;
  t.model_b = c.compare_name;
  t.first_frame = range.first;
  t.synthetic_gaze = d.meta().gaze && d.meta().gaze->pairing == "synthetic";
  t.steering_origin = steering_origin(d.meta());
  t.segments = c.segments;
  for (long f = range.first; f <= range.last; ++f) {
    if (c.cancel && *c.cancel) throw ExportCancelled();
    t.t.push_back(d.frames()[static_cast<std::size_t>(f)].t);
    t.human.push_back(d.frames()[static_cast<std::size_t>(f)].steering);
    const FramePrediction* p = prediction(c, f);
    t.predicted.push_back(p ? p->deterministic : NAN);
    t.mc_mean.push_back(p && p->mc_passes > 0 ? p->mc_mean : NAN);
    t.mc_var.push_back(p && p->mc_passes > 0 ? p->mc_var : NAN);
    if (!c.compare_name.empty()) {
      const FramePrediction* b = known_at(c.compare_predictions, f);
      t.predicted_b.push_back(b ? b->deterministic : NAN);
      t.mc_mean_b.push_back(b && b->mc_passes > 0 ? b->mc_mean : NAN);
      t.mc_var_b.push_back(b && b->mc_passes > 0 ? b->mc_var : NAN);
    }
    FrameGazeStats g = stats.frame(d, f, c.estimated);
    t.kl.push_back(g.vs_estimated ? g.vs_estimated->kl : NAN);
    t.cc.push_back(g.vs_estimated ? g.vs_estimated->cc : NAN);
  }
  return t;
}

std::vector<fs::path> planned_files(const DriveExportContext& c, const ExportPlan& p) {
  const std::string name = c.drive->folder_name();
  std::vector<fs::path> files;
  for (const FrameRange& r : p.ranges) {
    const std::string span = "_f" + six(r.first) + "-" + six(r.last);
    if (p.what.count(ExportWhat::overlay))
      for (long f = r.first; f <= r.last; ++f) files.push_back(p.out / (name + "_f" + six(f) + "_overlay.png"));
    if (p.what.count(ExportWhat::timeline)) files.push_back(p.out / (name + span + "_timeline.png"));
    if (p.what.count(ExportWhat::video)) files.push_back(p.out / (name + span + "_overlay.avi"));
    if (p.what.count(ExportWhat::frames))
      for (long f = r.first; f <= r.last; ++f) files.push_back(p.out / (name + "_frames") / (six(f) + ".png"));
  }
  if (p.what.count(ExportWhat::csv)) {
    files.push_back(p.out / (name + "_frames.csv"));
    files.push_back(p.out / (name + "_annotations.csv"));
  }
  return files;
}

static void write_png(const fs::path& path, const cv::Mat& img) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", img, buf)) throw IoError(path.string() + ": cannot encode the PNG");
  atomic_write_file(path, std::string_view(reinterpret_cast<const char*>(buf.data()), buf.size()));
}

std::vector<fs::path> run_export(const DriveExportContext& c, const ExportPlan& p,
                                 const std::function<void(long, long)>& progress) {
  std::vector<fs::path> files = planned_files(c, p);
  if (!p.force) {
    Problems exists;
    std::error_code ec;
    for (const auto& f : files)
      if (fs::exists(f, ec)) exists.error(f.string(), 0, "", "exists already (use --force to replace it)");
    if (exists.has_errors()) throw InputError(exists);
  }
  std::error_code ec;
  fs::create_directories(p.out, ec);
  if (!is_writable_directory(p.out)) throw IoError(p.out.string() + ": cannot create or write the export folder");
  FrameGazeStatsCalculator stats;
  OverlayOptions oo;
  oo.scale = p.scale;
  std::vector<fs::path> written;
  long done = 0, total = static_cast<long>(files.size());
  auto step = [&](const fs::path& f) {
    written.push_back(f);
    if (progress) progress(++done, total);
  };
  for (const FrameRange& r : p.ranges) {
    const std::string name = c.drive->folder_name(), span = "_f" + six(r.first) + "-" + six(r.last);
    if (p.what.count(ExportWhat::overlay))
      for (long f = r.first; f <= r.last; ++f) {
        if (c.cancel && *c.cancel) throw ExportCancelled();
        fs::path path = p.out / (name + "_f" + six(f) + "_overlay.png");
        write_png(path, render_overlay(overlay_data(c, f, stats), oo));
        step(path);
      }
    if (p.what.count(ExportWhat::frames)) {
      fs::create_directories(p.out / (name + "_frames"), ec);
      for (long f = r.first; f <= r.last; ++f) {
        if (c.cancel && *c.cancel) throw ExportCancelled();
        fs::path path = p.out / (name + "_frames") / (six(f) + ".png");
        write_png(path, *c.drive->image(f));
        step(path);
      }
    }
    if (p.what.count(ExportWhat::timeline)) {
      fs::path path = p.out / (name + span + "_timeline.png");
      write_png(path, render_timeline(timeline_data(c, r, stats)));
      step(path);
    }
    if (p.what.count(ExportWhat::video)) {
      fs::path path = p.out / (name + span + "_overlay.avi");
      fs::path tmp = p.out / ("." + path.filename().string() + ".tmp.avi");
      cv::VideoWriter video;
      // Whatever stops the video (a cancel, a full disk, an error), no partial file stays.
      struct RemoveUnlessKept {
        const fs::path& file;
        cv::VideoWriter& video;
        bool kept = false;
        ~RemoveUnlessKept() {
          if (kept) return;
          video.release();
          std::error_code e;
          fs::remove(file, e);
        }
      } guard{tmp, video};
      double fps = c.drive->meta().fps > 0 ? c.drive->meta().fps : 10;
      for (long f = r.first; f <= r.last; ++f) {
        if (c.cancel && *c.cancel) throw ExportCancelled();
        cv::Mat frame = render_overlay(overlay_data(c, f, stats), oo);
        if (!video.isOpened() && !video.open(tmp.string(), cv::CAP_OPENCV_MJPEG,
                                             cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, frame.size()))
          throw IoError(tmp.string() + ": cannot open an MJPG video writer");
        video.write(frame);
      }
      video.release();
      // OpenCV's writer does not report a failed write (a full disk): read the file back, every frame
      // counted and the last one decoded, before it takes the final name.
      const long want = r.last - r.first + 1;
      if (const long got = readable_video_frames(tmp); got != want)
        throw IoError(path.string() + ": write failed (a full disk?): the video holds " + std::to_string(got) + " of " +
                      std::to_string(want) + " frames; nothing was kept");
      fs::rename(tmp, path, ec);
      if (ec) throw IoError(path.string() + ": cannot move the video into place: " + ec.message());
      guard.kept = true;
      step(path);
    }
  }
  if (p.what.count(ExportWhat::csv)) {
    const Drive& d = *c.drive;
    std::vector<FrameTableRow> rows;
    FrameRange all = p.ranges.empty() ? FrameRange{0, d.frame_count() - 1}
                                      : FrameRange{p.ranges.front().first, p.ranges.back().last};
    for (long f = all.first; f <= all.last; ++f) {
      FrameTableRow r;
      r.frame = f;
      r.t = d.frames()[static_cast<std::size_t>(f)].t;
      r.steering = d.frames()[static_cast<std::size_t>(f)].steering;
      if (const FramePrediction* pr = prediction(c, f)) {
        r.predicted = pr->deterministic;
        if (pr->mc_passes > 0) {
          r.mc_mean = pr->mc_mean;
          r.mc_var = pr->mc_var;
        }
      }
      FrameGazeStats g = stats.frame(d, f, c.estimated);
      if (g.vs_estimated) {
        r.kl = g.vs_estimated->kl;
        r.cc = g.vs_estimated->cc;
      }
      rows.push_back(r);
    }
    fs::path frames_csv = p.out / (d.folder_name() + "_frames.csv"),
             ann = p.out / (d.folder_name() + "_annotations.csv");
    atomic_write_file(frames_csv, frames_table_csv(rows, c.segments));
    step(frames_csv);
    std::vector<double> t;
    for (const auto& row : d.frames()) t.push_back(row.t);
    atomic_write_file(ann, annotations_csv(c.segments, t, d.meta().fps));
    step(ann);
  }
  return written;
}

}  // namespace gd
