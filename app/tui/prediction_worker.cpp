#include "app/tui/prediction_worker.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace gd::app {

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
constexpr std::size_t kChunk = 4;  // frames per predictor call: small enough to re-prioritise quickly
}  // namespace

PredictionWorker::PredictionWorker(std::unique_ptr<Predictor> predictor, std::function<void()> wake)
    : predictor_(std::move(predictor)), wake_(std::move(wake)), thread_([this] { run(); }) {}

PredictionWorker::~PredictionWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    cancel_job_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void PredictionWorker::submit(PredictionJob job) {
  {
    std::lock_guard lock(mutex_);
    cancel_job_ = true;  // the running chunk stops; run() picks the new job up
    queue_.clear();
    for (long f : job.order)
      if (f >= 0 && f < static_cast<long>(job.known.size()) && !job.known[static_cast<std::size_t>(f)].known()) queue_.push_back(f);
    status_ = {true, job.drive, 0, static_cast<long>(queue_.size()), ""};
    job_ = std::move(job);
  }
  cv_.notify_all();
}

void PredictionWorker::prioritise(long frame) {
  std::lock_guard lock(mutex_);
  auto it = std::find(queue_.begin(), queue_.end(), frame);
  if (it == queue_.end() || it == queue_.begin()) return;
  queue_.erase(it);
  queue_.push_front(frame);
}

void PredictionWorker::cancel() {
  std::lock_guard lock(mutex_);
  cancel_job_ = true;
  queue_.clear();
  status_.running = false;
}

std::vector<PredictionWorker::Result> PredictionWorker::take() {
  std::lock_guard lock(mutex_);
  std::vector<Result> out;
  out.swap(results_);
  return out;
}

PredictionWorker::Status PredictionWorker::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

void PredictionWorker::save(const PredictionJob& job) {
  std::string note;
  if (!save_prediction_cache(job.source->path(), job.cache_key, job.known, &note)) {
    std::lock_guard lock(mutex_);
    status_.error = note;
  }
}

void PredictionWorker::run() {
  // Below the UI thread: keys must never wait for the MC job (nice 10 applies to this thread only).
  [[maybe_unused]] int rc = ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
  PredictionJob job;  // the worker's own copy of the current job
  bool have_job = false;
  double last_save = now_s();
  bool unsaved = false;
  while (true) {
    std::vector<long> frames;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || job_.has_value() || !queue_.empty(); });
      if (stop_) break;
      if (job_) {  // a new job replaces ours; keep what ours computed in its cache
        if (have_job && unsaved) {
          lock.unlock();
          save(job);
          lock.lock();
        }
        job = std::move(*job_);
        job_.reset();
        have_job = true;
        unsaved = false;
        cancel_job_ = false;
      }
      while (!queue_.empty() && frames.size() < kChunk) {
        frames.push_back(queue_.front());
        queue_.pop_front();
      }
      if (frames.empty()) {
        status_.running = false;
        continue;
      }
    }
    Problems problems;
    std::vector<FramePrediction> got;
    try {
      got = predictor_->predict_frames(*job.source, job.segments, frames, problems, &cancel_job_);
    } catch (const std::exception& e) {  // a worker failure becomes job state, never a dead UI
      std::lock_guard lock(mutex_);
      status_.error = e.what();
      status_.running = false;
      queue_.clear();
      continue;
    }
    {
      std::lock_guard lock(mutex_);
      if (cancel_job_) continue;  // replaced or cancelled meanwhile: these results belong to the old labels
      for (std::size_t i = 0; i < frames.size(); ++i) {
        job.known[static_cast<std::size_t>(frames[i])] = got[i];
        results_.push_back({job.id, job.drive, frames[i], got[i]});
      }
      status_.done += static_cast<long>(frames.size());
      if (!problems.empty()) status_.error = problems.items().front().str();
      if (queue_.empty()) status_.running = false;
    }
    unsaved = true;
    bool finished = status().done >= status().total;
    if (finished || now_s() - last_save > 3.0) {
      save(job);
      last_save = now_s();
      unsaved = false;
    }
    if (wake_) wake_();
  }
  if (have_job && unsaved) save(job);
}

}  // namespace gd::app
