#include "app/tui/review_session.hpp"

#include <algorithm>
#include <map>

namespace gd::app {

namespace fs = std::filesystem;

// The gaze models of the datasets opened, by path: each is read once and shared by its drives.
using GazeModels = std::map<std::string, std::shared_ptr<SharedGazeModel>>;

static void open_drive(const fs::path& dir, const Dataset* dataset, std::vector<DriveSession>& out,
                       std::optional<fs::path>& model, GazeModels& gaze_models, Problems& problems,
                       LabelStoreOptions options) {
  if (dataset && !model) model = dataset->model_path();
  try {
    Problems local;
    Drive drive = Drive::open(dir, local, BadFrames::keep);
    std::string reason;
    std::optional<LabelStore> labels;
    try {
      labels.emplace(LabelStore::open_for_edit(drive, local, options));
    } catch (const InputError& e) {
      // Locked by another editor or a read-only folder: review without editing, and say why.
      reason = e.problems().items().empty() ? "cannot edit" : e.problems().items().front().message;
      labels.emplace(LabelStore::open_read_only(drive, local));
    }
    for (const auto& p : local.items())
      if (p.severity == Severity::warning) problems.add(p);
    DriveSession s{std::move(drive), std::move(*labels), "seen", reason, std::nullopt, nullptr, ""};
    if (dataset) {
      s.split = to_string(dataset->split_of(s.drive.meta().track));
      s.dataset_dir = dataset->path();
    }
    std::shared_ptr<SharedGazeModel> gaze_model;
    if (auto path = gaze_model_for(std::nullopt, dataset, MissingGazeModel::kept)) {
      auto& shared = gaze_models[path->string()];
      if (!shared) shared = std::make_shared<SharedGazeModel>(*path);
      gaze_model = shared;
    }
    s.estimated = open_estimated_gaze(s.drive, gaze_model);
    out.push_back(std::move(s));
  } catch (const InputError& e) {
    std::string reason;
    for (auto p : e.problems().items()) {
      if (reason.empty() && p.severity == Severity::error) reason = p.str();
      p.severity = Severity::warning;  // this drive is listed without frames; the others open
      problems.add(p);
    }
    problems.warning(dir.string(), 0, "", "this drive was not opened");
    DriveSession s{Drive::unopened(dir),
                   LabelStore::none(dir),
                   "seen",
                   "",
                   std::nullopt,
                   nullptr,
                   reason.empty() ? "cannot be opened" : reason};
    if (dataset) {
      s.dataset_dir = dataset->path();
      s.split = "-";
    }
    out.push_back(std::move(s));
  }
}

// A folder with a drive's files but no drive.json: not a drive to the other commands, but the TUI
// lists it (greyed, "drive.json: not found") rather than leave it out without a word.
static bool looks_like_drive(const fs::path& dir) {
  std::error_code ec;
  return !is_drive_folder(dir) && (fs::is_regular_file(dir / "frames.csv", ec) || fs::is_directory(dir / "frames", ec));
}

// A dataset's drives, and its folders that look like drives without drive.json, by folder name.
static std::vector<fs::path> review_dirs(const Dataset& ds) {
  std::vector<fs::path> dirs = ds.drive_dirs();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(ds.path(), ec))
    if (e.is_directory(ec) && looks_like_drive(e.path())) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  return dirs;
}

ReviewSession ReviewSession::open(const std::vector<fs::path>& paths, Problems& problems, LabelStoreOptions options) {
  ReviewSession s;
  s.options_ = options;
  GazeModels gaze_models;
  for (const auto& path : paths) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      problems.warning(path.string(), 0, "", "not found");
      continue;
    }
    if (is_drive_folder(path)) {
      std::optional<Dataset> ds;
      if (auto parent = dataset_of_drive(path)) {
        Problems ignored;
        try {
          ds.emplace(Dataset::open(*parent, ignored));
        } catch (const InputError&) {
        }
      }
      open_drive(path, ds ? &*ds : nullptr, s.drives_, s.model_, gaze_models, problems, options);
    } else if (is_dataset_folder(path)) {
      Dataset ds = Dataset::open(path, problems);
      for (const auto& dir : review_dirs(ds)) open_drive(dir, &ds, s.drives_, s.model_, gaze_models, problems, options);
    } else if (looks_like_drive(path)) {
      open_drive(path, nullptr, s.drives_, s.model_, gaze_models, problems, options);
    } else {
      problems.warning(path.string(), 0, "", "expected a drive or dataset folder, found neither");
    }
  }
  if (std::all_of(s.drives_.begin(), s.drives_.end(), [](const DriveSession& d) { return !d.open_error.empty(); })) {
    Problems p = problems;
    p.error("", 0, "", "no drive could be opened");
    throw InputError(p);
  }
  return s;
}

std::optional<fs::path> ReviewSession::gaze_model_path(std::size_t i) const {
  return gaze_model_for(std::nullopt, drives_[i].dataset_dir, MissingGazeModel::kept);
}

bool ReviewSession::retry_edit(std::size_t i, Problems& problems) {
  DriveSession& s = drives_[i];
  if (s.labels.editable() || !s.open_error.empty()) return false;
  try {
    DriveLock::acquire(s.drive.path()).release();  // free now? (open_for_edit takes it for good)
    Problems local;
    LabelStore labels = LabelStore::open_for_edit(s.drive, local, options_);
    for (const auto& p : local.items())
      if (p.severity == Severity::warning) problems.add(p);
    s.labels = std::move(labels);
    s.read_only_reason.clear();
    return true;
  } catch (const InputError& e) {
    if (!e.problems().items().empty()) s.read_only_reason = e.problems().items().front().message;
    return false;
  }
}

ui::DriveState ReviewSession::drive_state(std::size_t i) const {
  const DriveSession& s = drives_[i];
  ui::DriveState d;
  d.name = s.drive.folder_name();
  d.track = s.drive.meta().track;
  d.split = s.split;
  d.frames = s.drive.frame_count();
  d.fps = s.drive.meta().fps;
  d.has_images = s.drive.has_images();
  d.synthetic_gaze = s.drive.meta().gaze && s.drive.meta().gaze->pairing == "synthetic";
  d.width = s.drive.meta().width;
  d.height = s.drive.meta().height;
  d.open_error = s.open_error;
  for (const auto& r : s.drive.frames()) {
    d.t.push_back(r.t);
    // A bad row's steering is not the file's: unknown on screen.
    d.steering.push_back(r.placeholder ? ui::kUnknown : static_cast<float>(r.steering));
  }
  for (const auto& [frame, problem] : s.drive.bad_frames()) d.bad_frames[frame] = problem.str();
  d.results.assign(static_cast<std::size_t>(d.frames), ui::FrameResult{});
  sync_labels(i, d);
  return d;
}

std::string ReviewSession::recovery_message() const {
  long edits = 0;
  int drives = 0;
  std::string name;
  for (const auto& d : drives_) {
    // Replayed entries that net out (an edit and its undo) recover nothing worth saying.
    if (d.labels.replayed_edits() == 0 || d.labels.unsaved_edits() == 0) continue;
    edits += d.labels.unsaved_edits();
    ++drives;
    name = d.drive.folder_name();
  }
  if (edits == 0) return "";
  const std::string what = std::to_string(edits) + (edits == 1 ? " edit" : " edits") + " recovered from ";
  return (drives == 1 ? name + ": " + what + "labels.journal"
                      : what + "the labels.journal of " + std::to_string(drives) + " drives") +
         " (:w saves them)";
}

void ReviewSession::sync_labels(std::size_t i, ui::DriveState& d) const {
  const DriveSession& s = drives_[i];
  d.segments = s.labels.segments();
  d.unsaved_edits = s.labels.unsaved_edits();
  d.editable = s.labels.editable();
  d.read_only_reason = s.open_error.empty() ? s.read_only_reason : "cannot be opened";
}

}  // namespace gd::app
