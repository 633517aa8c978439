#include "core/nn/thread_pool.hpp"

#include <chrono>

#include "core/nn/check.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define GD_PAUSE() _mm_pause()
#else
#define GD_PAUSE() ((void)0)
#endif

namespace gd::nn {

// Spin this long before sleeping on a condition variable (a wake-up costs tens of microseconds and
// layers are called back to back).
static constexpr auto spin_time = std::chrono::microseconds(50);

ThreadPool::ThreadPool(int threads) {
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  size_ = threads;
  blocks_ = std::make_unique<Block[]>(static_cast<std::size_t>(threads));
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker_loop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    idle_cv_.wait(lock, [&] { return active_ == 0; });
    stop_ = true;
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::work(int thread) {
  // Its own block, then the others' in turn.
  for (int i = 0; i < size_; ++i) {
    Block& b = blocks_[static_cast<std::size_t>((thread + i) % size_)];
    while (true) {
      const int task = b.next.fetch_add(1, std::memory_order_relaxed);
      if (task >= b.end) break;
      call_(ctx_, task, thread);
      if (done_tasks_.fetch_add(1, std::memory_order_acq_rel) + 1 == tasks_) {
        std::lock_guard<std::mutex> lock(mutex_);
        done_cv_.notify_all();
      }
    }
  }
}

void ThreadPool::dispatch(int tasks, Call call, void* ctx) {
  if (tasks <= 0) return;
  GD_CHECK(!in_run_.exchange(true, std::memory_order_acquire), "ThreadPool::run called by two threads at once");
  if (size_ == 1 || tasks == 1) {
    for (int t = 0; t < tasks; ++t) call(ctx, t, 0);
    in_run_.store(false, std::memory_order_release);
    return;
  }
  {
    std::unique_lock<std::mutex> lock(mutex_);
    // A worker that woke late for the previous job may still be looking for a task in it.
    idle_cv_.wait(lock, [&] { return active_ == 0; });
    call_ = call;
    ctx_ = ctx;
    tasks_ = tasks;
    for (int t = 0; t < size_; ++t) {
      Block& b = blocks_[static_cast<std::size_t>(t)];
      b.next.store(static_cast<int>(static_cast<long>(tasks) * t / size_), std::memory_order_relaxed);
      b.end = static_cast<int>(static_cast<long>(tasks) * (t + 1) / size_);
    }
    done_tasks_.store(0, std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  work(0);
  // Wait for the tasks other threads claimed: spin briefly, then sleep.
  auto until = std::chrono::steady_clock::now() + spin_time;
  while (done_tasks_.load(std::memory_order_acquire) != tasks) {
    if (std::chrono::steady_clock::now() > until) {
      std::unique_lock<std::mutex> lock(mutex_);
      done_cv_.wait(lock, [&] { return done_tasks_.load(std::memory_order_acquire) == tasks; });
      break;
    }
    GD_PAUSE();
  }
  in_run_.store(false, std::memory_order_release);
}

void ThreadPool::worker_loop(int thread) {
  std::uint64_t seen = 0;
  while (true) {
    auto until = std::chrono::steady_clock::now() + spin_time;
    while (generation_.load(std::memory_order_acquire) == seen && std::chrono::steady_clock::now() < until) GD_PAUSE();
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
      seen = generation_.load(std::memory_order_acquire);
      if (stop_) return;
      ++active_;
    }
    work(thread);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--active_ == 0) idle_cv_.notify_all();
    }
  }
}

}  // namespace gd::nn
