// The steps every gaze import shares: time order, rate, alignment, overlap, and the locked edit of
// the drive (gaze.csv, then drive.json, both atomic).
#include "core/import/gaze_import.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/drive/drive_lock.hpp"
#include "core/drive/drive_writer.hpp"
#include "core/util/format.hpp"

namespace gd {

namespace fs = std::filesystem;

const char* to_string(GazeFormat f) {
  switch (f) {
    case GazeFormat::pupil:
      return "pupil";
    case GazeFormat::tobii:
      return "tobii";
    case GazeFormat::tobii_tsv:
      return "tobii-tsv";
    case GazeFormat::dreyeve:
      return "dreyeve";
    case GazeFormat::datad:
      return "datad";
  }
  return "?";
}

std::optional<GazeFormat> parse_gaze_format(std::string_view s) {
  for (GazeFormat f :
       {GazeFormat::pupil, GazeFormat::tobii, GazeFormat::tobii_tsv, GazeFormat::dreyeve, GazeFormat::datad})
    if (s == to_string(f)) return f;
  return std::nullopt;
}

RawGaze read_gaze_file(GazeFormat format, const std::string& path, const GazeReadOptions& o, ImportReport& report) {
  switch (format) {
    case GazeFormat::pupil:
      return read_pupil_gaze(path, o, report);
    case GazeFormat::tobii:
      return read_tobii_csv_gaze(path, o, report);
    case GazeFormat::tobii_tsv:
      return read_tobii_tsv_gaze(path, o, report);
    case GazeFormat::dreyeve:
      return read_dreyeve_gaze(path, o, report);
    case GazeFormat::datad:
      return read_datad_gaze(path, o, report);
  }
  throw std::invalid_argument("read_gaze_file: unknown format");
}

void check_gaze_times(const RawGaze& raw, const std::string& path) {
  if (raw.samples.empty())
    throw InputError(path, 0, "",
                     "expected gaze samples, found none (every data row was rejected or the file has only a header)");
  Problems problems;
  double last = -INFINITY;
  long last_line = 0;
  for (const auto& s : raw.samples) {
    if (s.t < last)
      problems.error(path, s.line, raw.time_column,
                     "expected a time >= " + shortest(last) + " s (line " + std::to_string(last_line) +
                         "; times must not decrease), found " + shortest(s.t) + " s");
    last = s.t;
    last_line = s.line;
  }
  if (problems.has_errors()) throw InputError(problems);
}

void measure_rate(const std::vector<RawGazeSample>& samples, double& rate_hz, double& median_interval_s) {
  rate_hz = median_interval_s = 0;
  if (samples.size() < 2) return;
  const double span = samples.back().t - samples.front().t;
  if (span > 0) rate_hz = static_cast<double>(samples.size() - 1) / span;
  std::vector<double> steps;
  steps.reserve(samples.size());
  for (std::size_t i = 1; i < samples.size(); ++i) {
    double d = samples[i].t - samples[i - 1].t;
    if (d > 0) steps.push_back(d);
  }
  if (steps.empty()) return;
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  median_interval_s = *mid;
}

namespace {

// The drive time of frame f, extended beyond the ends at the drive's frame rate.
double frame_time(const std::vector<FrameRow>& frames, double fps, long f) {
  const long n = static_cast<long>(frames.size());
  const double step = fps > 0 ? 1.0 / fps : 0.1;
  if (n == 0) return static_cast<double>(f) * step;
  if (f < 0) return frames.front().t + static_cast<double>(f) * step;
  if (f >= n) return frames.back().t + static_cast<double>(f - n + 1) * step;
  return frames[static_cast<std::size_t>(f)].t;
}

}  // namespace

// t_drive = t + gaze clock t0 - drive clock t0 (+ the zone between a UTC and a local clock) + S.
static std::vector<GazeSample> align_by_clock(const RawGaze& raw, const std::vector<FrameRow>& frames,
                                              const GazeAlignment& a, const std::string& path,
                                              std::string& description) {
  if (!raw.clock)
    throw InputError(path, 0, "",
                     "expected a file that carries its clock for --align clock, found none (Pupil: info.player.json "
                     "beside the export or up to two folders above; Tobii Pro SDK CSV: system_time_stamp; Tobii "
                     "Studio TSV: Recording date and Recording time; DATAD: time); use --align time with --offset, "
                     "or gazedrop align to estimate the offset");
  if (!a.drive_clock)
    throw InputError("", 0, "--align",
                     "expected a drive that records its clock (drive.json clock: import udacity with timestamped "
                     "image names, import datad), found none; use --align time with --offset, or gazedrop align");
  const Clock& g = *raw.clock;
  const Clock& d = *a.drive_clock;
  double zone = 0;  // added to the gaze clock to bring it to the drive's
  std::string zone_text;
  if (g.zone != d.zone) {
    if (!a.zone_offset_s)
      throw InputError("", 0, "--clock-zone",
                       "expected the zone of the local clock (e.g. --clock-zone +01:00): the gaze clock (" + g.source +
                           ") is " + (g.zone == "utc" ? "UTC" : "local") + ", the drive's (" + d.source + ") " +
                           (d.zone == "utc" ? "UTC" : "local"));
    zone = g.zone == "utc" ? *a.zone_offset_s : -*a.zone_offset_s;
    zone_text = " + " + shortest(zone) + " s (--clock-zone)";
  }
  const double t_first = raw.samples.front().t, t_last = raw.samples.back().t;
  const double d_first = frames.empty() ? 0 : frames.front().t, d_last = frames.empty() ? 0 : frames.back().t;
  auto overlaps = [&](double gaze_t0) {
    const double shift = gaze_t0 + zone - d.t0_s + a.offset_s;
    return std::min(t_last + shift, d_last) > std::max(t_first + shift, d_first);
  };
  double t0 = g.t0_s;
  std::string which;
  if (!overlaps(t0) && g.other_t0_s && overlaps(*g.other_t0_s)) {
    t0 = *g.other_t0_s;
    which = " (the date read day first: month first gives no overlap)";
  }
  if (!overlaps(t0))
    throw InputError(path, 0, "",
                     "expected gaze and frames that overlap in time on their clocks, found the gaze from " +
                         clock_text(t_first + t0 + zone, d.zone) + " to " + clock_text(t_last + t0 + zone, d.zone) +
                         " (" + g.source + ") and the frames from " + clock_text(d.t0_s + d_first, d.zone) + " to " +
                         clock_text(d.t0_s + d_last, d.zone) + " (" + d.source +
                         "): they were not recorded together, or a clock is wrong (--offset shifts the gaze)");
  const double shift = t0 + zone - d.t0_s + a.offset_s;
  std::vector<GazeSample> out;
  out.reserve(raw.samples.size());
  for (const auto& s : raw.samples) out.push_back({s.t + shift, s.x, s.y, s.valid});
  description = "clock: t_drive = t_gaze + " + shortest(t0) + " s (" + g.source + ")" + zone_text + " - " +
                shortest(d.t0_s) + " s (" + d.source + ") + " + shortest(a.offset_s) + " s; the first sample at " +
                clock_text(t_first + t0 + zone, d.zone) + ", the drive's t = 0 at " + clock_text(d.t0_s, d.zone) +
                which;
  return out;
}

std::vector<GazeSample> align_gaze(const RawGaze& raw, const std::vector<FrameRow>& frames, double fps,
                                   const GazeAlignment& a, const std::string& path, std::string& description) {
  std::vector<GazeSample> out;
  out.reserve(raw.samples.size());
  if (raw.samples.empty()) return out;
  if (a.align == GazeAlign::time) {
    const double t0 = raw.samples.front().t;
    for (const auto& s : raw.samples) out.push_back({(s.t - t0) * a.rate + a.offset_s, s.x, s.y, s.valid});
    description =
        "time: t_drive = (t_gaze - " + shortest(t0) + " s) * " + shortest(a.rate) + " + " + shortest(a.offset_s) + " s";
    if (a.rate == 1 && a.offset_s == 0)
      description += " (the first sample at the drive's t = 0; --offset and --rate shift and scale it)";
    return out;
  }
  if (a.align == GazeAlign::clock) return align_by_clock(raw, frames, a, path, description);
  if (raw.index_column.empty())
    throw InputError(path, 0, "",
                     "expected a frame index for --align index, found none: this format has no frame index column (use "
                     "--align time)");
  Problems problems;
  const long i0 = raw.samples.front().index;
  for (std::size_t k = 1; k < raw.samples.size(); ++k)
    if (raw.samples[k].index < raw.samples[k - 1].index)
      problems.error(path, raw.samples[k].line, raw.index_column,
                     "expected an index >= " + std::to_string(raw.samples[k - 1].index) +
                         " (--align index needs a non-decreasing index), found " +
                         std::to_string(raw.samples[k].index));
  if (problems.has_errors()) throw InputError(problems);
  // Samples sharing an index are spread evenly over that frame's interval, in file order.
  for (std::size_t k = 0; k < raw.samples.size();) {
    std::size_t end = k;
    while (end < raw.samples.size() && raw.samples[end].index == raw.samples[k].index) ++end;
    const long f = raw.samples[k].index - i0;
    const double t_start = frame_time(frames, fps, f), t_next = frame_time(frames, fps, f + 1);
    const double n = static_cast<double>(end - k);
    for (std::size_t j = k; j < end; ++j) {
      const auto& s = raw.samples[j];
      const double t = t_start + (t_next - t_start) * static_cast<double>(j - k) / n + a.offset_s;
      out.push_back({t, s.x, s.y, s.valid});
    }
    k = end;
  }
  description = "index: " + raw.index_column + " " + std::to_string(i0) +
                " + f -> drive frame f (t_drive = frames.csv t of f + " + shortest(a.offset_s) +
                " s); the samples of one index are spread evenly up to the next frame's time";
  return out;
}

TimeOverlap time_overlap(const std::vector<GazeSample>& g, const std::vector<FrameRow>& frames, double window_s) {
  TimeOverlap o;
  o.window_s = window_s;
  o.frame_count = static_cast<long>(frames.size());
  if (!g.empty()) {
    o.gaze_start = g.front().t;
    o.gaze_end = g.back().t;
  }
  if (!frames.empty()) {
    o.drive_start = frames.front().t;
    o.drive_end = frames.back().t;
  }
  if (g.empty() || frames.empty()) return o;
  const double lo = std::max(o.gaze_start, o.drive_start), hi = std::min(o.gaze_end, o.drive_end);
  o.overlap_s = std::max(0.0, hi - lo);
  const double drive_span = o.drive_end - o.drive_start;
  o.drive_fraction = drive_span > 0 ? o.overlap_s / drive_span : (hi >= lo ? 1.0 : 0.0);
  // Frames with a valid sample in [t - window, t]: two pointers over the two sorted sequences.
  std::size_t next = 0;
  double last_valid = -INFINITY;
  for (const auto& r : frames) {
    while (next < g.size() && g[next].t <= r.t) {
      if (g[next].valid) last_valid = g[next].t;
      ++next;
    }
    if (last_valid >= r.t - window_s) ++o.frames_covered;
  }
  return o;
}

namespace {

std::string seconds(double s) { return fixed(s, 3) + " s"; }

}  // namespace

ImportReport import_gaze(const GazeImportOptions& o) {
  ImportReport report;
  report.importer = to_string(o.format);
  report.input = o.file.string();
  report.drive = o.drive.string();
  const std::string path = o.file.string();
  std::error_code ec;
  if (!fs::is_directory(o.drive, ec) || !fs::exists(o.drive / "drive.json", ec))
    throw InputError(
        o.drive.string(), 0, "",
        fs::is_directory(o.drive, ec)
            ? "expected a drive folder (with drive.json), found a folder without one"
            : "expected an existing drive folder (import its frames first, e.g. gazedrop import udacity), found none");
  if (!(o.alignment.rate > 0) || !std::isfinite(o.alignment.rate))
    throw InputError("", 0, "--rate", "expected a factor > 0, found " + shortest(o.alignment.rate));
  if (!std::isfinite(o.alignment.offset_s))
    throw InputError("", 0, "--offset", "expected a finite number of seconds, found " + shortest(o.alignment.offset_s));
  if (o.alignment.align == GazeAlign::index && o.alignment.rate != 1)
    throw InputError("", 0, "--rate",
                     "expected no --rate with --align index (the drive's frame times give the clock), found " +
                         shortest(o.alignment.rate));

  // Parse before locking: a refused file never touches the drive.
  RawGaze raw = read_gaze_file(o.format, path, o.read, report);
  check_gaze_times(raw, path);
  measure_rate(raw.samples, report.rate_hz, report.median_interval_s);

  DriveLock lock = DriveLock::acquire(o.drive);
  Problems drive_problems;
  Drive drive = Drive::open(o.drive, drive_problems);
  if (drive_problems.warning_count() > 0)
    report.notes.push_back("the drive has " + std::to_string(drive_problems.warning_count()) +
                           " warnings (see gazedrop info " + o.drive.string() + ")");
  if (o.format == GazeFormat::dreyeve && drive.has_images()) {
    // X, Y are pixels of the glasses' own video; the drive's frames (the roof camera's, for
    // frame_gar) show another view, so the fractions would put the point in the wrong place.
    const FrameSize etg = o.read.frame_size.value_or(FrameSize{960, 720});
    if (drive.meta().width != etg.width || drive.meta().height != etg.height)
      throw InputError(path, 0, "X, Y",
                       "expected a drive of the eye-tracking glasses' frames (" + to_string(etg) + "), found one of " +
                           std::to_string(drive.meta().width) + "x" + std::to_string(drive.meta().height) +
                           " (the roof camera's, if frame_gar names them): DR(eye)VE's X, Y are pixels of the "
                           "glasses' video and cannot be placed in another camera's frames. Its gaze on the roof "
                           "camera's frames is video_saliency.avi: gazedrop import dreyeve RUN_DIR --out DRIVE "
                           "imports it as the drive's gaze maps");
  }
  if (fs::exists(o.drive / "gaze.csv", ec) && !o.force)
    throw InputError((o.drive / "gaze.csv").string(), 0, "",
                     "the drive has gaze already (" + std::to_string(drive.gaze().size()) +
                         " samples); use --force to replace them");
  if (drive.recorded_gaze_map_count() > 0)
    report.notes.push_back("the drive has " + std::to_string(drive.recorded_gaze_map_count()) +
                           " recorded gaze maps in gaze_maps/; they win over gaze.csv on their frames");

  GazeAlignment alignment = o.alignment;
  if (alignment.align == GazeAlign::clock) alignment.drive_clock = drive_clock(drive.meta());
  std::vector<GazeSample> samples =
      align_gaze(raw, drive.frames(), drive.meta().fps, alignment, path, report.alignment);
  report.drive_rate_hz = o.alignment.align == GazeAlign::index  ? 0
                         : o.alignment.align == GazeAlign::time ? report.rate_hz / o.alignment.rate
                                                                : report.rate_hz;
  if (o.alignment.align == GazeAlign::index) {
    std::vector<RawGazeSample> in_drive_time(raw.samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) in_drive_time[i].t = samples[i].t;
    double median = 0;
    measure_rate(in_drive_time, report.drive_rate_hz, median);
  }
  report.overlap = time_overlap(samples, drive.frames());
  const TimeOverlap& ov = *report.overlap;
  report.written = static_cast<long>(samples.size());
  report.valid =
      static_cast<long>(std::count_if(samples.begin(), samples.end(), [](const GazeSample& s) { return s.valid; }));
  if (report.valid == 0 && report.written > 0) {
    // Not a question of alignment: say why the samples are invalid.
    std::string why;
    for (const auto& r : report.invalid.items())
      why += (why.empty() ? "" : ", ") + r.reason + ": " + std::to_string(r.count);
    throw InputError(path, 0, "",
                     "expected valid gaze samples, found none: every one of the " + std::to_string(report.written) +
                         " samples is invalid (" + why + ")");
  }
  if (ov.frames_covered == 0)
    throw InputError(path, 0, "",
                     "expected gaze during the drive, found none: the samples span " + seconds(ov.gaze_start) + " .. " +
                         seconds(ov.gaze_end) + " of drive time (" + std::to_string(report.valid) +
                         " valid), the frames " + seconds(ov.drive_start) + " .. " + seconds(ov.drive_end) +
                         ", and no frame has a valid sample in the " + fixed(ov.window_s, 1) +
                         " s before it; check --offset, --rate and --align");
  long before = 0, after = 0;
  for (const auto& s : samples) {
    before += s.t < ov.drive_start;
    after += s.t > ov.drive_end;
  }
  if (before + after > 0)
    report.notes.push_back(std::to_string(before + after) + " samples lie outside the frames' time (" +
                           std::to_string(before) + " before the first frame, " + std::to_string(after) +
                           " after the last); kept in gaze.csv");
  if (ov.drive_fraction < 0.999)
    report.notes.push_back("the gaze covers only " + fixed(100 * ov.drive_fraction, 1) + "% of the drive's time");

  report.pairing = o.synthetic ? "synthetic" : "recorded";
  DriveMeta meta = drive.meta();
  meta.gaze = GazeInfo{report.drive_rate_hz, raw.device, report.pairing};
  nlohmann::json provenance = {{"format", to_string(o.format)},
                               {"file", fs::absolute(o.file, ec).lexically_normal().string()},
                               {"align", o.alignment.align == GazeAlign::time    ? "time"
                                         : o.alignment.align == GazeAlign::index ? "index"
                                                                                 : "clock"},
                               {"offset_s", o.alignment.offset_s},
                               {"rate", o.alignment.rate},
                               {"t_gaze_first", raw.samples.front().t},
                               {"rows_read", report.rows_read},
                               {"rows_rejected", report.rejected.total()},
                               {"samples", report.written},
                               {"valid", report.valid}};
  if (o.format == GazeFormat::pupil) provenance["min_confidence"] = o.read.min_confidence;
  if (o.read.frame_size) provenance["frame_size"] = to_string(*o.read.frame_size);
  meta.extra["gaze_import"] = provenance;
  write_gaze_csv(o.drive, samples);
  write_drive_json(o.drive, meta);
  return report;
}

}  // namespace gd
