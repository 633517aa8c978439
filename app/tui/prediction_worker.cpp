#include "app/tui/prediction_worker.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

#include "core/util/clock.hpp"

namespace gd::app {

namespace {
constexpr std::size_t kChunk = 4;  // frames per predictor call: small enough to re-prioritise quickly
}  // namespace

struct PredictionWorker::State {
  std::unique_ptr<Predictor> predictor;
  std::function<void()> wake;
  mutable std::mutex mutex;
  std::condition_variable cv;
  std::optional<PredictionJob> job;  // guarded by mutex
  std::deque<long> queue;            // frames still to compute
  std::vector<Result> results;
  Status status;
  std::atomic<bool> stop{false}, cancel_job{false};
  bool exited = false;  // guarded by mutex: run() returned
};

namespace {
std::atomic<int> g_abandoned{0};
}

int PredictionWorker::abandoned_threads() { return g_abandoned; }

PredictionWorker::PredictionWorker(std::unique_ptr<Predictor> predictor, std::function<void()> wake, int nice)
    : state_(std::make_shared<State>()) {
  state_->predictor = std::move(predictor);
  state_->wake = std::move(wake);
  thread_ = std::thread([s = state_, nice] {
    run(*s, nice);
    std::lock_guard lock(s->mutex);
    s->exited = true;
    s->cv.notify_all();
  });
}

PredictionWorker::~PredictionWorker() {
  std::unique_lock lock(state_->mutex);
  state_->stop = true;
  state_->cancel_job = true;
  state_->cv.notify_all();
  const bool exited =
      state_->cv.wait_for(lock, std::chrono::duration<double>(stop_timeout_s), [&] { return state_->exited; });
  if (!exited) state_->wake = nullptr;  // the UI it would wake may be gone
  lock.unlock();
  if (exited) {
    thread_.join();
  } else {
    // Stuck in a call that ignores the cancel flag: the quit or the model switch goes on without it.
    thread_.detach();
    ++g_abandoned;
  }
}

const Predictor& PredictionWorker::predictor() const { return *state_->predictor; }

void PredictionWorker::submit(PredictionJob job) {
  State& s = *state_;
  {
    std::lock_guard lock(s.mutex);
    s.cancel_job = true;  // the running chunk stops; run() picks the new job up
    s.queue.clear();
    for (long f : job.order)
      if (f >= 0 && f < static_cast<long>(job.known.size()) && !job.known[static_cast<std::size_t>(f)].known())
        s.queue.push_back(f);
    s.status = {true, job.drive, 0, static_cast<long>(s.queue.size()), 0, ""};
    s.job = std::move(job);
  }
  s.cv.notify_all();
}

void PredictionWorker::prioritise(long frame) {
  State& s = *state_;
  std::lock_guard lock(s.mutex);
  auto it = std::find(s.queue.begin(), s.queue.end(), frame);
  if (it == s.queue.end() || it == s.queue.begin()) return;
  s.queue.erase(it);
  s.queue.push_front(frame);
}

void PredictionWorker::cancel() {
  State& s = *state_;
  std::lock_guard lock(s.mutex);
  s.cancel_job = true;
  s.queue.clear();
  s.status.running = false;
}

std::vector<PredictionWorker::Result> PredictionWorker::take() {
  std::lock_guard lock(state_->mutex);
  std::vector<Result> out;
  out.swap(state_->results);
  return out;
}

PredictionWorker::Status PredictionWorker::status() const {
  std::lock_guard lock(state_->mutex);
  return state_->status;
}

void PredictionWorker::save(State& s, const PredictionJob& job) {
  if (!job.save_cache) return;
  std::string note;
  if (!save_prediction_cache(job.source->path(), job.cache_key, job.known, &note)) {
    std::lock_guard lock(s.mutex);
    s.status.error = note;
  }
}

void PredictionWorker::run(State& s, int nice) {
  // Below the UI thread: keys must never wait for the MC job (the niceness applies to this thread only).
  [[maybe_unused]] int rc = ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), nice);
  PredictionJob job;  // the worker's own copy of the current job
  bool have_job = false;
  double last_save = now_s();
  bool unsaved = false;
  while (true) {
    std::vector<long> frames;
    {
      std::unique_lock lock(s.mutex);
      s.cv.wait(lock, [&] { return s.stop || s.job.has_value() || !s.queue.empty(); });
      if (s.stop) break;
      if (s.job) {  // a new job replaces ours; keep what ours computed in its cache
        if (have_job && unsaved) {
          lock.unlock();
          save(s, job);
          lock.lock();
        }
        job = std::move(*s.job);
        s.job.reset();
        have_job = true;
        unsaved = false;
        s.cancel_job = false;
      }
      while (!s.queue.empty() && frames.size() < kChunk) {
        frames.push_back(s.queue.front());
        s.queue.pop_front();
      }
      if (frames.empty()) {
        s.status.running = false;
        continue;
      }
    }
    Problems problems;
    std::vector<FramePrediction> got;
    std::vector<std::string> skipped;
    try {
      got = s.predictor->predict_frames(*job.source, job.segments, frames, problems, &s.cancel_job, &skipped);
    } catch (const std::exception& e) {  // a worker failure becomes job state, never a dead UI
      std::lock_guard lock(s.mutex);
      s.status.error = e.what();
      s.status.running = false;
      s.queue.clear();
      continue;
    }
    bool finished = false;
    {
      std::lock_guard lock(s.mutex);
      if (s.cancel_job) continue;  // replaced or cancelled meanwhile: these results belong to the old labels
      // A bad frame is skipped, not a failure of the job: it stays unknown and is reported with its result.
      for (std::size_t i = 0; i < frames.size(); ++i) {
        job.known[static_cast<std::size_t>(frames[i])] = got[i];
        s.results.push_back({job.id, job.drive, frames[i], got[i], skipped[i]});
        if (!skipped[i].empty()) ++s.status.skipped;
      }
      s.status.done += static_cast<long>(frames.size());
      if (s.queue.empty()) s.status.running = false;
      finished = s.status.done >= s.status.total;
    }
    unsaved = true;
    if (finished || now_s() - last_save > 3.0) {
      save(s, job);
      last_save = now_s();
      unsaved = false;
    }
    std::function<void()> wake;
    {
      std::lock_guard lock(s.mutex);
      wake = s.wake;
    }
    if (wake) wake();
  }
  if (have_job && unsaved) save(s, job);
}

}  // namespace gd::app
