// The review TUI's retraining, from `:retrain` to the new model in use: checks that there is a
// dataset and a current model, starts the child (RetrainJob) on the saved labels, shows its progress
// in the Jobs panel, and when it is done compares the new model (A) with the old one (B) on the same
// frames until the reviewer decides: `:model accept` makes it the dataset's current model (the old
// one goes to dataset.json's model history), `:model reject` deletes it and keeps the old one.
// `:model revert` goes back one model.
// Messages for the status line go into the state's message.
#pragma once
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/tui/prediction_state.hpp"
#include "app/tui/retrain_job.hpp"
#include "app/tui/review_session.hpp"
#include "views/app_state.hpp"

namespace gd::app {

class RetrainFlow {
 public:
  RetrainFlow(ui::AppState& state, PredictionState& predictions, PredictionState& compare);
  // A running child is stopped and its partial model deleted (~RetrainJob).
  ~RetrainFlow();
  void stop() { job_.reset(); }

  // The executable that retrains (default: this one, /proc/self/exe).
  void set_executable(std::filesystem::path exe) { executable_ = std::move(exe); }
  void set_launcher(std::vector<std::string> words) { launcher_ = std::move(words); }
  const RetrainJob* job() const { return job_.get(); }
  bool running() const { return job_ && !job_->finished(); }
  // The output file of the running retraining ("retrained-2.gdm").
  std::string output_name() const { return job_ ? job_->request().out.filename().string() : ""; }

  // Retrains the model in use on the labels of `drive`'s dataset for `epochs` epochs. The child
  // reads the labels from disk: `save` saves every drive's edits first and returns false when some
  // could not be saved (nothing is started then).
  void start(const DriveSession& drive, int epochs, const std::function<bool()>& save);
  // Takes the child's progress into the state; a finished retraining is reported (and its model
  // made current when it succeeded). True when something changed.
  bool poll();
  // Stops the running retraining; false when none runs.
  bool cancel();
  // Makes the dataset's previous model current again (dataset.json's model history).
  void revert(const DriveSession& drive);
  // The retrained model waits for `:model accept` or `:model reject`.
  bool awaiting_decision() const { return decision_.has_value(); }
  // What a quit leaves undecided ("models/retrained-2.gdm is kept, dataset.json still names
  // real.gdm"); "" when nothing waits.
  std::string undecided_note() const;
  void accept();
  void reject();

 private:
  void finish();
  void say(std::string m, bool error = false);

  struct Decision {
    std::filesystem::path dataset, retrained, previous;
  };

  ui::AppState& state_;
  PredictionState& predictions_;
  PredictionState& compare_;
  std::optional<Decision> decision_;
  std::unique_ptr<RetrainJob> job_;
  std::filesystem::path executable_ = "/proc/self/exe";
  std::vector<std::string> launcher_;  // the config's retrain_mpi
};

}  // namespace gd::app
