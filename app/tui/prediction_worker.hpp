// The background MC job of the review TUI: one worker thread that owns the predictor and computes a
// drive's predictions (deterministic + MC) frame by frame in the order it is given (nearest to the
// cursor first), publishes results for the UI thread to take, saves them to the drive's cache every
// few seconds and at the end, and can be re-prioritised, replaced or cancelled at any moment. It
// never touches ncurses; it wakes the UI loop through a callback. Its destructor never waits long: a
// frame that does not finish within a bounded time leaves the thread behind (docs/review-tui.md,
// "Background jobs").
#pragma once
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/infer/drive_predictions.hpp"

namespace gd::app {

struct PredictionJob {
  long id = 0;    // the UI's number for this job: results carry it
  int drive = 0;  // index in the session (for the UI)
  const Drive* source = nullptr;
  Segments segments;                   // the labels the predictions use (they pick the network)
  std::string cache_key;               // where to save (prediction_cache_key)
  bool save_cache = true;              // false for a read-only drive: nothing is written into it
  std::vector<FramePrediction> known;  // one per frame; known entries are kept, the rest computed
  std::vector<long> order;             // frames to compute, in this order
};

class PredictionWorker {
 public:
  // `nice`: the worker thread's niceness (10 for the current model; the compared model's below it).
  PredictionWorker(std::unique_ptr<Predictor> predictor, std::function<void()> wake, int nice = 10);
  // Cancels the job and joins the thread, waiting at most `stop_timeout_s`; a thread still busy
  // then (a library call that never returns) is detached with the state it uses, and counted by
  // abandoned_threads().
  ~PredictionWorker();
  PredictionWorker(const PredictionWorker&) = delete;
  PredictionWorker& operator=(const PredictionWorker&) = delete;

  static constexpr double stop_timeout_s = 2.0;
  // Worker threads left running by a destructor in this process: exit with _exit, not exit, then.
  static int abandoned_threads();

  const Predictor& predictor() const;
  // Replaces the current job (the old one stops after its current frames, its results are saved).
  void submit(PredictionJob job);
  // Computes this frame next, if the current job has it pending.
  void prioritise(long frame);
  void cancel();

  struct Result {
    long job = 0;
    int drive = 0;
    long frame = 0;
    FramePrediction prediction;
    std::string skipped;  // a bad frame (a bad row, an image that fails to decode): why it stays unknown
  };
  std::vector<Result> take();  // results since the last call, in the order computed

  struct Status {
    bool running = false;
    int drive = -1;
    long done = 0, total = 0;  // frames of the job (bad frames skipped included)
    long skipped = 0;          // bad frames skipped: their results stay unknown, the job goes on
    std::string error;         // the last failure of the job itself (a cache not written)
  };
  Status status() const;

 private:
  struct State;  // what the thread uses; shared with it, so that a detached thread never dangles
  static void run(State& s, int nice);
  static void save(State& s, const PredictionJob& job);

  std::shared_ptr<State> state_;
  std::thread thread_;
};

}  // namespace gd::app
