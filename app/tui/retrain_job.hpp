// Retraining from the TUI as a child process: `gazedrop train DATASET --init CURRENT --out NEW
// --threads 1 --progress-fd 3` at lower priority (nice 10), its progress read from a pipe as JSON
// lines without ever blocking the UI; then two `gazedrop eval --json` children measure the
// validation MAE before and after on seen and unseen tracks. A killed or failing child is reported
// with its message (the last lines of its log); the UI and the labels are never affected.
#pragma once
#include <sys/types.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace gd::app {

struct RetrainRequest {
  std::filesystem::path executable;  // this gazedrop
  // Words before the train command line, e.g. mpirun -np 4 --hostfile hosts (docs/training.md);
  // the progress then comes on the launcher's stdout, which mpirun forwards from rank 0.
  std::vector<std::string> launcher;
  std::filesystem::path dataset, current_model, out, log;
  int epochs = 2;
};

struct MaePair {
  double seen = NAN, unseen = NAN;
};

class RetrainJob {
 public:
  enum class Phase { training, evaluating, done, failed, cancelled };

  explicit RetrainJob(RetrainRequest r);  // starts the train child; throws IoError
  // A child still running is stopped (SIGTERM, SIGKILL after 1 s) and reaped; the model file is
  // deleted unless the job is done or only its evaluation failed (the model is whole then).
  ~RetrainJob();
  RetrainJob(const RetrainJob&) = delete;
  RetrainJob& operator=(const RetrainJob&) = delete;

  // Reads what the children wrote and notices their exits; true when something changed. Never blocks.
  bool poll();
  void cancel();  // SIGINT to the child: it stops after its current step; the partial model is deleted
  // True while a child (train or eval) runs: a cancelled job is over once this is false.
  bool child_running() const { return child_ > 0; }

  Phase phase() const { return phase_; }
  bool finished() const { return phase_ == Phase::done || phase_ == Phase::failed || phase_ == Phase::cancelled; }
  const RetrainRequest& request() const { return req_; }

  struct EpochPoint {
    std::string network;
    int epoch = 0;
    double loss = NAN, val_mae = NAN;
  };
  const std::vector<EpochPoint>& epochs() const { return epochs_; }
  // The latest step: network, epoch/epochs, step/steps, running loss, ETA in s.
  std::string network() const { return network_; }
  int epoch() const { return epoch_; }
  int epochs_total() const { return epochs_total_; }
  long step() const { return step_; }
  long steps() const { return steps_; }
  double loss() const { return loss_; }
  double eta_s() const { return eta_s_; }
  double fraction() const;
  const MaePair& before() const { return before_; }
  const MaePair& after() const { return after_; }
  const std::string& message() const { return message_; }  // why it failed, or a note

 private:
  pid_t spawn(const std::vector<std::string>& args, int progress_fd, int stdout_fd);
  void handle_line(const std::string& line);
  void start_eval(bool after);
  void fail(const std::string& why);
  std::string log_tail() const;
  void remove_partial_model() const;

  RetrainRequest req_;
  Phase phase_ = Phase::training;
  pid_t child_ = -1;
  pid_t train_pid_ = -1;
  std::chrono::steady_clock::time_point cancelled_at_;  // the train child (its temporary file is named after it)
  int pipe_ = -1;                                       // the child's progress (train) or stdout (eval)
  std::string buffer_, eval_out_;
  bool eval_after_ = false;
  bool trained_ = false;  // the train child exited 0: its model file is whole
  std::vector<EpochPoint> epochs_;
  std::string network_, message_;
  int epoch_ = 0, epochs_total_ = 0;
  long step_ = 0, steps_ = 0;
  double loss_ = NAN, eta_s_ = NAN;
  MaePair before_, after_;
};

}  // namespace gd::app
