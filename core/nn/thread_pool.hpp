// A small persistent thread pool for the NN engine: size()-1 worker threads started once, plus the
// calling thread; no allocation and no thread creation per call.
//
// Work is a set of tasks [0, n) cut into one contiguous block per thread. Each thread claims the
// tasks of its own block first (an atomic counter per block), then those left in the others' blocks,
// so a thread that the shared machine deschedules does not hold the others up; and since layer after
// layer gives a thread the same samples, it mostly reads what it wrote itself, from its own cache
// (with one shared counter the samples went to either thread at random). Callers make what a task computes
// independent of which thread runs it (a thread index is given only to pick a scratch buffer), and
// reduce per-task results in task order: results are then bit for bit the same for any thread count.
#pragma once
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace gd::nn {

// Rows per task of element-wise work over rows of `per_row` floats: about 32k floats per task.
inline int rows_grain(std::size_t per_row) {
  return static_cast<int>(std::max<std::size_t>(1, 32768 / std::max<std::size_t>(per_row, 1)));
}

class ThreadPool {
 public:
  // threads <= 0: one per hardware thread.
  explicit ThreadPool(int threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return size_; }

  // Calls fn(task, thread) once for every task in [0, tasks), thread in [0, size()), and returns when
  // all are done. fn must not throw and must not call run() on the same pool. One caller at a time:
  // code that runs networks on two threads at once gives each its own pool.
  template <class F>
  void run(int tasks, F&& fn) {
    using Fn = std::remove_reference_t<F>;
    dispatch(
        tasks, [](void* ctx, int task, int thread) { (*static_cast<Fn*>(ctx))(task, thread); }, &fn);
  }

  // fn(begin, end, thread) over [0, n) in blocks of `grain` (the last one shorter): the blocks depend
  // only on n and grain, never on the thread count.
  template <class F>
  void parallel_for(int n, int grain, F&& fn) {
    grain = std::max(1, grain);
    run((n + grain - 1) / grain, [&](int task, int thread) {
      const int begin = task * grain;
      fn(begin, std::min(n, begin + grain), thread);
    });
  }

 private:
  using Call = void (*)(void*, int, int);
  void dispatch(int tasks, Call call, void* ctx);
  void work(int thread);  // claims tasks of the current job until none is left
  void worker_loop(int thread);

  int size_ = 1;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_cv_, idle_cv_;
  // The current job: written under mutex_ while no worker is inside work() (active_ == 0), before
  // generation_ is bumped. A worker that sleeps through a job is never waited for.
  Call call_ = nullptr;
  void* ctx_ = nullptr;
  int tasks_ = 0;
  int active_ = 0;  // workers inside work(), guarded by mutex_
  struct alignas(64) Block {
    std::atomic<int> next{0};  // the block's next unclaimed task
    int end = 0;
  };
  std::unique_ptr<Block[]> blocks_;  // size_ of them: thread t's block of the current job
  std::atomic<int> done_tasks_{0};
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<bool> in_run_{false};  // catches two callers at once (a programmer error)
  bool stop_ = false;
};

}  // namespace gd::nn
