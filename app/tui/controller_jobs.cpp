// The controller's background work: polling the jobs (predictions, retraining, exports), exports
// and model switches, and the read-only drives' locks.
#include <algorithm>

#include "app/tui/controller.hpp"
#include "core/util/clock.hpp"
#include "views/commands.hpp"

namespace gd::app {

bool Controller::load_model(const std::optional<std::filesystem::path>& model) {
  std::string why;
  if (predictions_.load_model(model, &why)) return true;
  set_message("model not loaded: " + why, true);
  return false;
}

bool Controller::load_compare(const std::optional<std::filesystem::path>& model) {
  if (model && !predictions_.model_path()) {
    set_message("nothing to compare with: there is no current model (A)", true);
    return false;
  }
  std::string why;
  if (!compare_.load_model(model, &why)) {
    set_message("model B not loaded: " + why, true);
    return false;
  }
  if (model)
    set_message("comparing A " + state_.drive()->model_name + " with B " + state_.compare_model +
                ": :worst diff, :set flag=diff>p95; :compare off ends it");
  else
    set_message("comparison ended");
  return true;
}

void Controller::start_export(bool segment) {
  if (export_ && !export_->done()) {
    set_message("an export is still running", true);
    return;
  }
  const DriveSession& s = session_drive();
  ExportPlan plan;
  plan.out = state_.export_dir;
  plan.force = true;  // the TUI's own export folder: a second e on a frame replaces its file
  if (segment) {
    auto seg = segment_at(state_.drive()->segments, state_.cursor);
    if (!seg) {
      set_message("no segment under the cursor: E exports a segment, e the frame", true);
      return;
    }
    plan.ranges = {{seg->start, seg->end - 1}};
    plan.what = {ExportWhat::timeline};
    if (s.drive.has_images()) plan.what.insert(ExportWhat::overlay);
  } else {
    if (!s.drive.has_images()) {
      set_message("this drive has no images: E exports a segment's timeline", true);
      return;
    }
    plan.ranges = {{state_.cursor, state_.cursor}};
    plan.what = {ExportWhat::overlay};
  }
  export_.reset();
  export_ = std::make_unique<ExportTask>(s.drive, s.labels.segments(), predictions_.of(state_.active),
                                         state_.drive()->model_name,
                                         session_.gaze_model_path(static_cast<std::size_t>(state_.active)), plan,
                                         compare_.of(state_.active), state_.compare_model);
  set_message("exporting into " + state_.export_dir + "/ ...");
}

void Controller::cancel_jobs(const std::string& which) {
  const auto& names = ui::job_names();
  if (!which.empty() && std::find(names.begin(), names.end(), which) == names.end()) {
    set_message("expected :cancel [JOB] with JOB mc, export or retrain, found '" + which + "'", true);
    return;
  }
  auto wanted = [&](const char* name) { return which.empty() || which == name; };
  std::vector<std::string> what;
  if (wanted("retrain") && retrain_.cancel()) what.push_back("the retraining (its partial model is deleted)");
  if (wanted("export") && export_ && !export_->done() && !export_->cancelled()) {
    export_->cancel();
    what.push_back("the export (the files it wrote stay)");
  }
  // Both models' MC jobs (A's and, when comparing, B's): what they computed stays, cached.
  bool mc = false;
  if (wanted("mc")) {
    mc = predictions_.cancel();
    if (compare_.cancel()) mc = true;
    if (mc) what.push_back("the MC job");
  }
  if (what.empty()) {
    set_message(which.empty()   ? "nothing to cancel (no MC job, export or retraining is running)"
                : which == "mc" ? "nothing to cancel: the MC job is not running"
                                : "nothing to cancel: no " + std::string(which == "retrain" ? "retraining" : "export") +
                                      " is running",
                true);
    return;
  }
  std::string list;
  for (std::size_t i = 0; i < what.size(); ++i) list += (i == 0 ? "" : i + 1 == what.size() ? " and " : ", ") + what[i];
  // How to get the MC job back (docs/review-tui.md, "Background jobs").
  set_message("cancelling " + list + "..." +
              (mc ? "; :set mc=" + std::to_string(predictions_.mc_passes()) + " restarts the MC job" : ""));
}

std::vector<ui::AppState::QuitJob> Controller::quit_effects() const {
  std::vector<ui::AppState::QuitJob> jobs;
  if (retrain_.running())
    jobs.push_back({"retraining " + retrain_.output_name(), "stops it; its partial model file is deleted"});
  if (export_ && !export_->done())
    jobs.push_back({"an export (" + std::to_string(export_->files_done()) + "/" +
                        std::to_string(export_->files_total()) + " files)",
                    "stops it before its next frame; the files it wrote stay"});
  for (const auto& j : state_.jobs)
    if (j.running && j.name.find("MC") != std::string::npos)
      jobs.push_back({"the " + j.name + " job (" + j.detail + ")", "stops it; what it computed is cached"});
  return jobs;
}

void Controller::poll_export(std::vector<ui::JobStatus>& jobs, bool& changed) {
  if (!export_) return;
  if (!export_->done()) {
    jobs.push_back({export_->label(), export_->fraction(), export_->detail(), true, false});
    return;
  }
  std::string error = export_->error();
  auto files = export_->files();
  export_.reset();
  changed = true;
  if (error == "cancelled") {
    set_message("export cancelled (the files it wrote before stay in " + state_.export_dir + "/)");
    return;
  }
  if (!error.empty()) {
    set_message("export failed: " + error, true);
    return;
  }
  if (files.size() == 1)
    set_message("wrote " + files[0].string());
  else if (!files.empty())
    set_message("wrote " + std::to_string(files.size()) + " files: " + files.front().filename().string() + " ... " +
                files.back().filename().string() + " in " + state_.export_dir);
}

// Every 2 s: a read-only drive whose other editor has ended becomes editable, and a drive still
// locked names its current holder (never the pid of one that is gone).
bool Controller::recheck_locks() {
  const double now = now_s();
  if (now - last_lock_check_ < 2.0) return false;
  last_lock_check_ = now;
  bool changed = false;
  for (std::size_t i = 0; i < session_.drives().size(); ++i) {
    ui::DriveState& d = state_.drives[i];
    if (d.editable) continue;
    const std::string before = d.read_only_reason;
    Problems warnings;
    const bool now_editable = session_.retry_edit(i, warnings);
    if (now_editable && static_cast<int>(i) == state_.active) {
      sync_labels();             // the other editor may have saved other labels
      predictions_.start_job();  // its results are cached from now on
      compare_.start_job();
    } else {
      session_.sync_labels(i, d);
    }
    if (now_editable) {
      set_message(d.name + " is editable now: its edit lock is free (the other gazedrop has ended)");
      changed = true;
    } else if (d.read_only_reason != before) {
      if (static_cast<int>(i) == state_.active) set_message("read-only: " + d.read_only_reason, true);
      changed = true;
    }
  }
  return changed;
}

bool Controller::poll_jobs() {
  bool changed = recheck_locks();
  if (retrain_.poll()) changed = true;
  const bool computing = state_.frame.mc_computing, b_computing = state_.frame.mc_b_computing;
  std::vector<ui::JobStatus> jobs;
  const bool a_results = predictions_.poll(jobs), b_results = compare_.poll(jobs);
  poll_export(jobs, changed);
  if (a_results || b_results || computing != state_.frame.mc_computing || b_computing != state_.frame.mc_b_computing ||
      jobs.size() != state_.jobs.size())
    changed = true;
  for (std::size_t i = 0; !changed && i < jobs.size(); ++i)
    changed = jobs[i].detail != state_.jobs[i].detail || jobs[i].fraction != state_.jobs[i].fraction ||
              jobs[i].failed != state_.jobs[i].failed;
  state_.jobs = std::move(jobs);
  // An open :worst list follows the MC jobs as they fill in.
  if ((a_results || b_results) && state_.mode == ui::Mode::list && !state_.list.rank.empty()) refresh_worst();
  return changed;
}

}  // namespace gd::app
