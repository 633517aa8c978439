// `gazedrop info PATH [--json] [--deep]`: a drive's or a dataset's summary and the problems found.
// Read-only: it never writes into the folder.
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/command_table.hpp"
#include "core/drive/dataset.hpp"
#include "core/drive/drive.hpp"
#include "core/drive/video_index.hpp"
#include "core/gaze/gaze_map.hpp"
#include "core/labels/drive_summary.hpp"
#include "core/labels/label_store.hpp"
#include "core/util/format.hpp"

namespace gd::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct InfoOptions {
  std::string path;
  bool json = false, deep = false;
};

struct DeepCheck {
  long decoded = 0, failed = 0, gaze_maps_failed = 0;
};

DeepCheck deep_check(const Drive& d, Problems& problems) {
  DeepCheck c;
  Progress progress("checking " + d.folder_name(), d.frame_count());
  for (long i = 0; i < d.frame_count(); ++i) {
    if (d.has_images()) {
      try {
        d.image(i);
        ++c.decoded;
      } catch (const InputError& e) {
        ++c.failed;
        for (auto p : e.problems().items()) problems.add(p);
      }
    }
    if (d.has_recorded_gaze_map(i)) {
      try {
        load_gaze_map_png(d.gaze_map_path(i), 8, 8);
      } catch (const InputError& e) {
        ++c.gaze_maps_failed;
        for (auto p : e.problems().items()) problems.add(p);
      }
    }
    progress.update(i + 1);
  }
  return c;
}

struct DriveReport {
  fs::path path;
  std::optional<Drive> drive;
  std::optional<DriveSummary> summary;
  std::string label_source;
  long generation = 0, unsaved = 0;
  Segments segments;
  std::optional<DeepCheck> deep;
  Problems problems{20};
  std::string split = "seen";
};

DriveReport inspect_drive(const fs::path& dir, bool deep, const Dataset* dataset) {
  DriveReport r;
  r.path = dir;
  try {
    r.drive.emplace(Drive::open(dir, r.problems, 8u << 20));
  } catch (const InputError&) {
    return r;  // the problems are in r.problems already
  }
  try {
    LabelStore labels = LabelStore::open_read_only(*r.drive, r.problems);
    r.segments = labels.segments();
    r.generation = labels.generation();
    r.unsaved = labels.unsaved_edits();
    r.label_source = labels.from_button() ? "derived from overtake_button"
                                          : "labels.json generation " + std::to_string(labels.generation());
  } catch (const InputError& e) {
    // Said with the file and the reason; the summary shows what the overtake button gives.
    r.problems.append(e.problems());
    std::vector<bool> button;
    for (const auto& row : r.drive->frames()) button.push_back(row.overtake_button);
    r.segments = segments_from_button(button);
    r.label_source = "labels unreadable (see problems): derived from overtake_button";
  }
  r.summary = summarize(*r.drive, r.segments);
  if (deep) r.deep = deep_check(*r.drive, r.problems);
  if (dataset) r.split = to_string(dataset->split_of(r.drive->meta().track));
  return r;
}

json report_json(const DriveReport& r) {
  json j = {{"path", r.path.string()}, {"ok", !r.problems.has_errors()}, {"problems", problems_json(r.problems)}};
  if (!r.drive) return j;
  const DriveMeta& m = r.drive->meta();
  j["name"] = m.name;
  j["folder"] = r.drive->folder_name();
  j["track"] = m.track;
  j["split"] = r.split;
  j["source"] = m.source;
  j["frames_kind"] = to_string(m.frames);
  j["width"] = m.width;
  j["height"] = m.height;
  if (r.drive->is_video()) {
    j["video"] = {{"file", m.video}, {"indexed", false}};
    if (const VideoIndex* ix = r.drive->video_index_if_known())
      j["video"] = {
          {"file", m.video}, {"indexed", true}, {"frames", ix->frame_count()}, {"key_frames", ix->keys.size()}};
  }
  j["summary"] = to_json(*r.summary);
  j["labels"] = {{"source", r.label_source},
                 {"generation", r.generation},
                 {"unsaved_edits", r.unsaved},
                 {"segments", segments_to_json(r.segments)}};
  if (r.drive->meta().gaze)
    j["gaze_device"] = {{"device", m.gaze->device}, {"pairing", m.gaze->pairing}, {"rate_hz", m.gaze->rate_hz}};
  if (r.deep)
    j["deep"] = {
        {"decoded", r.deep->decoded}, {"failed", r.deep->failed}, {"gaze_maps_failed", r.deep->gaze_maps_failed}};
  return j;
}

std::string percent(double f) { return fixed(100.0 * f, 1) + "%"; }

void print_report(const DriveReport& r) {
  std::cout << (r.drive ? r.drive->folder_name() : r.path.filename().string()) << "  (" << r.path.string() << ")\n";
  if (r.drive) {
    const DriveMeta& m = r.drive->meta();
    const DriveSummary& s = *r.summary;
    std::cout << "  track      " << m.track << " (" << r.split << ")"
              << (m.source.empty() ? "" : ", source: " + m.source) << "\n";
    std::cout << "  frames     " << s.frames << " " << to_string(m.frames) << " " << m.width << "x" << m.height << ", "
              << fixed(s.duration_s, 1) << " s at " << (m.fps == std::round(m.fps) ? shortest(m.fps) : fixed(m.fps, 2))
              << " fps\n";
    if (r.drive->is_video()) {
      std::cout << "  video      " << m.video;
      if (const VideoIndex* ix = r.drive->video_index_if_known())
        std::cout << ", " << ix->frame_count() << " frames indexed, " << ix->keys.size() << " key frames";
      else
        std::cout << ", not indexed yet (on first use, or now with --deep)";
      std::cout << "\n";
    }
    std::cout << "  steering   " << fixed(s.steering_min, 2) << " .. " << fixed(s.steering_max, 2)
              << " deg, mean |steering| " << fixed(s.steering_mean_abs, 2) << " deg\n";
    std::cout << "  speed      " << fixed(s.speed_min, 1) << " .. " << fixed(s.speed_max, 1) << " m/s\n";
    if (r.drive->has_recovery_column()) std::cout << "  recovery   " << s.recovery_frames << " frames\n";
    if (s.gaze_samples > 0 || s.recorded_gaze_maps > 0) {
      std::cout << "  gaze       ";
      if (s.gaze_samples > 0)
        std::cout << s.gaze_samples << " samples at " << fixed(s.gaze_rate_hz, 1) << " Hz, "
                  << percent(static_cast<double>(s.gaze_valid) / static_cast<double>(s.gaze_samples)) << " valid, ";
      if (s.recorded_gaze_maps > 0) std::cout << s.recorded_gaze_maps << " recorded maps, ";
      std::cout << percent(s.gaze_coverage) << " of frames covered";
      if (m.gaze)
        std::cout << " (" << (m.gaze->device.empty() ? "device unknown" : m.gaze->device) << ", " << m.gaze->pairing
                  << ")";
      std::cout << "\n";
    } else {
      std::cout << "  gaze       none\n";
    }
    std::cout << "  segments   " << s.overtake_segments << " overtake (" << s.overtake_frames << " frames), "
              << s.exclude_segments << " exclude (" << s.exclude_frames << " frames); " << r.label_source;
    if (r.unsaved > 0) std::cout << ", " << r.unsaved << " unsaved edits in labels.journal";
    std::cout << "\n";
    if (r.deep)
      std::cout << "  checked    " << r.deep->decoded << " frames decoded, " << r.deep->failed << " failed"
                << (r.deep->gaze_maps_failed ? ", " + std::to_string(r.deep->gaze_maps_failed) + " gaze maps failed"
                                             : "")
                << "\n";
  }
  if (r.problems.empty()) {
    std::cout << "  problems   none\n";
  } else {
    std::cout << "  problems   " << r.problems.error_count() << " errors, " << r.problems.warning_count()
              << " warnings\n";
    for (const auto& line : r.problems.lines()) std::cout << "    " << line << "\n";
  }
}

bool failed(const DriveReport& r) {
  return r.problems.has_errors() || (r.deep && (r.deep->failed || r.deep->gaze_maps_failed));
}

int run_info(const InfoOptions& o) {
  fs::path path = o.path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path.string(), 0, "", "not found (expected a drive or dataset folder)");
  if (is_drive_folder(path)) {
    std::optional<Dataset> ds;
    if (auto parent = dataset_of_drive(path)) {
      Problems ignored;
      try {
        ds.emplace(Dataset::open(*parent, ignored));
      } catch (const InputError&) {
      }
    }
    DriveReport r = inspect_drive(path, o.deep, ds ? &*ds : nullptr);
    if (o.json)
      std::cout
          << json({{"kind", "drive"}, {"drive", report_json(r)}}).dump(2, ' ', false, json::error_handler_t::replace)
          << "\n";  // never throws on odd bytes
    else
      print_report(r);
    return failed(r) ? exit_failed : exit_ok;
  }
  if (!is_dataset_folder(path))
    throw InputError(path.string(), 0, "",
                     "expected a drive folder (with drive.json) or a dataset (folders of drives), found neither");
  Problems dproblems;
  Dataset ds = Dataset::open(path, dproblems);
  std::vector<DriveReport> reports;
  for (const auto& dir : ds.drive_dirs()) reports.push_back(inspect_drive(dir, o.deep, &ds));
  bool any_failed = dproblems.has_errors();
  long frames = 0;
  double duration = 0;
  for (const auto& r : reports) {
    any_failed = any_failed || failed(r);
    if (r.summary) {
      frames += r.summary->frames;
      duration += r.summary->duration_s;
    }
  }
  if (o.json) {
    json drives = json::array();
    for (const auto& r : reports) drives.push_back(report_json(r));
    json j = {{"kind", "dataset"},
              {"path", path.string()},
              {"has_dataset_json", ds.meta().has_file},
              {"seen", ds.meta().seen},
              {"unseen", ds.meta().unseen},
              {"model", ds.meta().model},
              {"gaze_model", ds.meta().gaze_model},
              {"frames", frames},
              {"duration_s", duration},
              {"drives", drives},
              {"problems", problems_json(dproblems)}};
    std::cout << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n";  // never throws on odd bytes
    return any_failed ? exit_failed : exit_ok;
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
    return s.empty() ? "-" : s;
  };
  std::cout << "dataset " << path.string() << ": " << reports.size() << " drives, " << frames << " frames, "
            << fixed(duration, 1) << " s\n";
  if (ds.meta().has_file)
    std::cout << "  seen " << join(ds.meta().seen) << "; unseen " << join(ds.meta().unseen) << "\n";
  else
    std::cout << "  no dataset.json: every drive counts as seen\n";
  std::cout << "  model " << (ds.meta().model.empty() ? "none" : ds.meta().model) << "; gaze model "
            << (ds.meta().gaze_model.empty() ? "none" : ds.meta().gaze_model) << "\n\n";
  for (const auto& r : reports) print_report(r);
  if (!dproblems.empty()) print_problems(dproblems);
  return any_failed ? exit_failed : exit_ok;
}

}  // namespace

int run_info(const std::string& path, bool json, bool deep) { return run_info(InfoOptions{path, json, deep}); }

void add_info_command(CLI::App& app, CommandTable& table) {
  auto opts = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand("info", "Summarise a drive or a dataset and list the problems found (read-only)");
  sub->add_option("PATH", opts->path, "A drive folder or a dataset folder")->required();
  sub->add_flag("--json", opts->json, "Print one JSON object instead of text");
  sub->add_flag("--deep", opts->deep, "Also decode every frame and gaze map");
  sub->footer("Exit status: 0 = ok (warnings allowed), 1 = problems found, 2 = usage error.");
  table.add(sub, [opts] { return guarded([&] { return run_info(*opts); }); });
}

}  // namespace gd::app
