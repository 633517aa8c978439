// The NN thread pool: every task runs exactly once per run, thread indices stay in range, blocks of
// parallel_for do not depend on the thread count, and thousands of back-to-back runs (the way layers
// call it) neither lose nor repeat work.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "core/nn/thread_pool.hpp"

using gd::nn::ThreadPool;

TEST(ThreadPool, RunsEveryTaskOnceForAnyPoolSize) {
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    for (int tasks : {0, 1, 2, 7, 100}) {
      std::vector<std::atomic<int>> hits(static_cast<std::size_t>(tasks));
      std::atomic<bool> bad_thread{false};
      pool.run(tasks, [&](int task, int thread) {
        hits[static_cast<std::size_t>(task)]++;
        if (thread < 0 || thread >= threads) bad_thread = true;
      });
      for (auto& h : hits) EXPECT_EQ(h.load(), 1) << threads << " threads, " << tasks << " tasks";
      EXPECT_FALSE(bad_thread);
    }
  }
}

TEST(ThreadPool, ParallelForBlocksDependOnlyOnSizeAndGrain) {
  auto blocks = [](int threads) {
    ThreadPool pool(threads);
    std::vector<std::pair<int, int>> seen(10, {-1, -1});
    pool.parallel_for(37, 4, [&](int b, int e, int) { seen[static_cast<std::size_t>(b / 4)] = {b, e}; });
    return seen;
  };
  auto one = blocks(1);
  EXPECT_EQ(one, blocks(2));
  EXPECT_EQ(one, blocks(3));
  EXPECT_EQ(one.back(), (std::pair<int, int>{36, 37}));
}

TEST(ThreadPool, ManyBackToBackRunsLoseNothing) {
  ThreadPool pool(2);
  long total = 0;
  for (int r = 0; r < 20000; ++r) {
    std::atomic<long> sum{0};
    const int tasks = 1 + r % 5;
    pool.run(tasks, [&](int task, int) { sum += task + 1; });
    ASSERT_EQ(sum.load(), tasks * (tasks + 1) / 2) << "run " << r;
    total += sum;
  }
  EXPECT_GT(total, 0);
}

// Each thread starts on its own contiguous block of the tasks (so layer after layer it gets the same
// samples): with 4 tasks on 2 threads, the worker's first task is 2, the first of its block. Task 0
// (the caller's) waits until a task has started on the other thread, so the worker cannot find the
// caller's block exhausted first.
TEST(ThreadPool, EachThreadStartsOnItsOwnBlockOfTasks) {
  ThreadPool pool(2);
  for (int r = 0; r < 20; ++r) {
    std::atomic<int> first_on_worker{-1};
    pool.run(4, [&](int task, int thread) {
      if (thread == 1) {
        int none = -1;
        first_on_worker.compare_exchange_strong(none, task);
      }
      if (task == 0) {
        const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (first_on_worker.load() < 0 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      }
    });
    ASSERT_EQ(first_on_worker.load(), 2) << "run " << r;
  }
}
