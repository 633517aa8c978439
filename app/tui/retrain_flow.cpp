#include "app/tui/retrain_flow.hpp"

#include <algorithm>
#include <cmath>

#include "core/drive/dataset.hpp"
#include "core/util/csv.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd::app {

RetrainFlow::RetrainFlow(ui::AppState& state, PredictionState& predictions, PredictionState& compare)
    : state_(state), predictions_(predictions), compare_(compare) {
  std::error_code ec;
  if (auto exe = std::filesystem::read_symlink("/proc/self/exe", ec); !ec) executable_ = exe;
}

RetrainFlow::~RetrainFlow() = default;

void RetrainFlow::say(std::string m, bool error) {
  state_.message = std::move(m);
  state_.message_is_error = error;
}

namespace {
// models/retrained-N.gdm with N one above the highest there.
std::filesystem::path next_retrained_path(const std::filesystem::path& models) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(models, ec)) {
    std::string name = e.path().filename().string();
    if (name.rfind("retrained-", 0) == 0 && name.size() > 14 && name.substr(name.size() - 4) == ".gdm")
      if (auto k = parse_int(name.substr(10, name.size() - 14))) n = std::max(n, static_cast<int>(*k));
  }
  return models / ("retrained-" + std::to_string(n + 1) + ".gdm");
}
}  // namespace

void RetrainFlow::start(const DriveSession& s, int epochs, const std::function<bool()>& save) {
  if (running()) {
    say("a retraining is running (:cancel stops it)", true);
    return;
  }
  if (decision_) {
    say(decision_->retrained.filename().string() + " waits: :model accept or :model reject first", true);
    return;
  }
  if (!s.dataset_dir) {
    say("retraining needs a dataset (a folder with dataset.json) around the drive", true);
    return;
  }
  const std::optional<std::filesystem::path> current = predictions_.model_path();
  if (!current) {
    say("retraining needs a current model: the dataset names none (gazedrop train makes one)", true);
    return;
  }
  if (!save()) {
    say("labels not saved: not retraining", true);
    return;
  }
  std::filesystem::path models = *s.dataset_dir / "models";
  std::error_code ec;
  std::filesystem::create_directories(models, ec);
  std::filesystem::path out = next_retrained_path(models);
  RetrainRequest r;
  r.executable = executable_;
  r.launcher = launcher_;
  r.dataset = *s.dataset_dir;
  r.current_model = *current;
  r.out = out;
  r.log = std::filesystem::path(out).replace_extension(".log");
  r.epochs = epochs;
  try {
    job_ = std::make_unique<RetrainJob>(r);
  } catch (const IoError& e) {
    say(std::string("retraining not started: ") + e.what(), true);
    return;
  }
  state_.retrain = {};
  state_.retrain.visible = true;
  state_.retrain.out = out.filename().string();
  state_.retrain.phase = "training";
  say("retraining " + out.filename().string() + " from " + current->filename().string() + " (" +
      std::to_string(epochs) + " epochs, low priority, one core); log in " + r.log.string());
}

bool RetrainFlow::poll() {
  if (!job_) return false;
  if (!job_->poll() && !job_->finished()) return false;
  ui::RetrainView& v = state_.retrain;
  const RetrainJob& j = *job_;
  static const char* phases[] = {"training", "evaluating", "done", "failed", "cancelled"};
  v.phase = phases[static_cast<int>(j.phase())];
  v.network = j.network();
  v.epoch = j.epoch();
  v.epochs = j.epochs_total();
  v.step = j.step();
  v.steps = j.steps();
  v.loss = j.loss();
  v.eta_s = j.eta_s();
  v.fraction = j.phase() == RetrainJob::Phase::evaluating ? 0.97 : j.fraction();
  v.series.clear();
  for (const auto& e : j.epochs()) {
    if (v.series.empty() || v.series.back().network != e.network) v.series.push_back({e.network, {}, {}});
    v.series.back().losses.push_back(static_cast<float>(e.loss));
    v.series.back().maes.push_back(static_cast<float>(e.val_mae));
  }
  v.before_seen = j.before().seen;
  v.before_unseen = j.before().unseen;
  v.after_seen = j.after().seen;
  v.after_unseen = j.after().unseen;
  v.message = j.phase() == RetrainJob::Phase::evaluating ? "measuring validation MAE before and after" : j.message();
  if (j.finished() && !j.child_running()) finish();  // a cancelled child is reaped (and its file deleted) first
  return true;
}

bool RetrainFlow::cancel() {
  if (!running()) return false;
  job_->cancel();
  return true;
}

void RetrainFlow::finish() {
  std::unique_ptr<RetrainJob> j = std::move(job_);
  if (j->phase() == RetrainJob::Phase::failed) {
    say("retraining failed: " + j->message() + " (the current model and the labels are unchanged)", true);
    return;
  }
  if (j->phase() == RetrainJob::Phase::cancelled) {
    say(j->message());
    return;
  }
  const RetrainRequest& r = j->request();
  // The new model runs as A beside the old one as B: the reviewer sees where they differ before
  // deciding (a retraining can make the unseen MAE worse).
  decision_ = Decision{r.dataset, r.out, r.current_model};
  predictions_.load_model(r.out);
  compare_.load_model(r.current_model);
  auto f = [](double x) { return std::isnan(x) ? std::string("n/a") : fixed(x, 4); };
  state_.retrain.awaiting_decision = true;
  state_.retrain.message = "keep it? :model accept | :model reject";
  const bool worse = j->after().unseen > j->before().unseen;
  say("retrained: validation MAE seen " + f(j->before().seen) + " -> " + f(j->after().seen) + ", unseen " +
          f(j->before().unseen) + " -> " + f(j->after().unseen) + " deg" + (worse ? " (unseen worse)" : "") +
          "; A is " + r.out.filename().string() + ", B the old model: :model accept or :model reject",
      worse);
}

void RetrainFlow::accept() {
  if (!decision_) {
    say("no retrained model waits for a decision", true);
    return;
  }
  try {
    set_dataset_model(decision_->dataset, decision_->retrained, true);
  } catch (const std::exception& e) {
    say(std::string("dataset.json not updated: ") + e.what() + " (the retrained model still waits)", true);
    return;
  }
  compare_.unload();
  say(decision_->retrained.filename().string() + " is the current model (:model revert goes back)");
  state_.retrain.awaiting_decision = false;
  state_.retrain.message = "accepted: now current; :model revert goes back";
  decision_.reset();
}

void RetrainFlow::reject() {
  if (!decision_) {
    say("no retrained model waits for a decision", true);
    return;
  }
  compare_.unload();
  predictions_.load_model(decision_->previous);
  std::error_code ec;
  std::filesystem::remove(decision_->retrained, ec);
  std::filesystem::remove(std::filesystem::path(decision_->retrained).replace_extension(".log"), ec);
  say(decision_->retrained.filename().string() + " deleted; " + decision_->previous.filename().string() +
      " stays the current model");
  state_.retrain.awaiting_decision = false;
  state_.retrain.message = "rejected: deleted";
  decision_.reset();
}

std::string RetrainFlow::undecided_note() const {
  if (!decision_) return "";
  return decision_->retrained.string() +
         " was neither accepted nor rejected: it is kept, and dataset.json still names " +
         decision_->previous.filename().string();
}

void RetrainFlow::revert(const DriveSession& s) {
  if (decision_) {
    say(decision_->retrained.filename().string() + " waits: :model accept or :model reject first", true);
    return;
  }
  if (!s.dataset_dir) {
    say("no dataset around this drive", true);
    return;
  }
  try {
    std::optional<std::string> previous = revert_dataset_model(*s.dataset_dir);
    if (!previous) {
      say("no previous model to go back to", true);
      return;
    }
    predictions_.load_model(*s.dataset_dir / *previous);
    say("back to " + *previous + " (dataset.json updated; the retrained file is kept)");
  } catch (const std::exception& e) {
    say(std::string("not reverted: ") + e.what(), true);
  }
}

}  // namespace gd::app
