// The ranks of a data-parallel run as threads of one test process: run_ranks(N, fn) calls fn(rank's
// Collective) on N threads at once, each allgather meeting the others' as MPI's would.
#pragma once
#include <barrier>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/train/collective.hpp"

namespace gd::test {

class ThreadRanks {
 public:
  explicit ThreadRanks(int n) : n_(n), sends_(static_cast<std::size_t>(n)), barrier_(n) {}

  class Rank final : public Collective {
   public:
    Rank(ThreadRanks& all, int rank) : all_(all), rank_(rank) {}
    int rank() const override { return rank_; }
    int size() const override { return all_.n_; }
    void allgather(const void* send, std::size_t bytes, void* recv) override {
      all_.sends_[static_cast<std::size_t>(rank_)] = send;
      all_.barrier_.arrive_and_wait();
      for (int r = 0; r < all_.n_; ++r)
        std::memcpy(static_cast<char*>(recv) + bytes * static_cast<std::size_t>(r),
                    all_.sends_[static_cast<std::size_t>(r)], bytes);
      all_.barrier_.arrive_and_wait();  // nobody changes its buffer before all have copied it
    }
    void sendrecv(int partner, const void* send, std::size_t bytes, void* recv) override {
      all_.sends_[static_cast<std::size_t>(rank_)] = send;
      all_.barrier_.arrive_and_wait();  // every rank is in the same round of pairs
      std::memcpy(recv, all_.sends_[static_cast<std::size_t>(partner)], bytes);
      all_.barrier_.arrive_and_wait();
    }
    [[noreturn]] void abort(int) override { throw std::runtime_error("a rank aborted the run"); }

   private:
    ThreadRanks& all_;
    int rank_;
  };

  void run(const std::function<void(Collective&)>& fn) {
    std::vector<std::thread> threads;
    for (int r = 0; r < n_; ++r)
      threads.emplace_back([this, r, &fn] {
        Rank me(*this, r);
        fn(me);
      });
    for (auto& t : threads) t.join();
  }

 private:
  int n_;
  std::vector<const void*> sends_;
  std::barrier<> barrier_;
};

inline void run_ranks(int n, const std::function<void(Collective&)>& fn) {
  ThreadRanks ranks(n);
  ranks.run(fn);
}

}  // namespace gd::test
