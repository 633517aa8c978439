// SlotReduction: the deterministic reduction of per-sample gradients (a layer's weight and bias
// gradients) over a batch split into groups. The groups [0, groups) are cut into at most max_slots
// slots (fixed runs of consecutive groups); each slot sums its groups into its own buffer, on whichever
// thread claims it, and reduce_into() adds the slot buffers into the destination in slot order.
//
// Why the order is fixed: float addition is not associative, so a sum whose order followed the threads
// would change in its last bits with the thread count or the scheduling. Here the slot ranges depend
// only on the number of groups, a slot's sum runs in group order, and the slots are added in slot order:
// the gradients are bit for bit the same for any thread count (tests/nn check it). A reduction of
// gradients over processes (data-parallel training) must keep the same rule: fixed ranges, fixed order.
#pragma once
#include <cstddef>
#include <cstring>
#include <vector>

#include "core/nn/tensor.hpp"
#include "core/nn/thread_pool.hpp"

namespace gd::nn {

class SlotReduction {
 public:
  static constexpr int max_slots = 8;

  // Calls fn(g0, g1, grad, thread) once per slot, in parallel on the pool: the slot's groups [g0, g1)
  // and its buffer grad of `floats` floats, zeroed. fn accumulates into grad and must not throw. The
  // buffers only grow (no allocation once the largest batch has been seen).
  template <class F>
  void run(ThreadPool& pool, int groups, std::size_t floats, F&& fn) {
    prepare(groups, floats);
    pool.run(slots_, [&](int slot, int thread) {
      float* grad = buffers_[static_cast<std::size_t>(slot)].data();
      std::memset(grad, 0, sizeof(float) * floats_);
      fn(range_begin(slot), range_begin(slot + 1), grad, thread);
    });
  }

  // dst[i] += the slots' buffers at [offset + i], for i in [0, count), slot 0 first.
  void reduce_into(float* dst, std::size_t offset, std::size_t count) const;

  int slots() const { return slots_; }

 private:
  void prepare(int groups, std::size_t floats);
  int range_begin(int slot) const { return static_cast<int>(static_cast<long>(groups_) * slot / slots_); }

  std::vector<FloatBuffer> buffers_;  // per slot
  int groups_ = 0, slots_ = 0;
  std::size_t floats_ = 0;
};

}  // namespace gd::nn
