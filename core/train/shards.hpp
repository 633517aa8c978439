// Shards: how a training run splits its frames and each batch so that the model does not depend on
// how many processes train it (docs/training.md, "Several processes").
//
// A frame belongs to shard key % K (its key: its position in the dataset's frame list). Each global
// batch of B takes a fixed share of B from every shard; each shard's gradient is computed on its own
// (one forward and backward over its share), and the shards' gradients are summed along a fixed
// binary tree over the K shards. A rank owns K / N consecutive shards and prepares only their
// frames. Since nothing of this depends on N, 1, 2 or 4 processes with the same K compute the same
// sums, and so write the same model file. With K = 1 the run is the classic one: one batch of B over
// one shuffled list.
#pragma once
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "core/input/frame_set.hpp"
#include "core/train/collective.hpp"

namespace gd {

struct ShardPlan {
  int shards = 1;  // K
  int ranks = 1, rank = 0;

  // Throws InputError (naming `option`) unless ranks divides shards and shards <= batch.
  static ShardPlan make(int shards, const Collective& c, int batch, const char* option = "--shards");
  int local() const { return shards / ranks; }
  int first() const { return rank * local(); }
  int shard_of(std::uint32_t key) const { return static_cast<int>(key % static_cast<std::uint32_t>(shards)); }
  bool mine(std::uint32_t key) const {
    const int s = shard_of(key);
    return s >= first() && s < first() + local();
  }
  // The samples shard s gives each global batch of `batch`: the batch cut at multiples of batch / K.
  int sub_batch(int s, int batch) const {
    return static_cast<int>(static_cast<long>(batch) * (s + 1) / shards - static_cast<long>(batch) * s / shards);
  }
};

// Per local shard, the entries of `indices` (into `frames`) that belong to it, in their order.
std::vector<std::vector<std::size_t>> split_by_shard(const PreparedFrames& frames, std::span<const std::size_t> indices,
                                                     const ShardPlan& plan);

// Every shard's counts of `categories` things, from the local shards' (local() x categories, row per
// shard): shards x categories, shard 0's row first.
std::vector<long> gather_counts(Collective& c, const ShardPlan& plan, std::span<const long> local, int categories);

// The steps of an epoch: step t takes [t * b_s, (t + 1) * b_s) of each shard s's list (b_s its
// sub-batch), until the longest list is used up.
class ShardSteps {
 public:
  ShardSteps(const ShardPlan& plan, int batch, std::vector<long> sizes);
  long steps() const { return steps_; }
  std::pair<std::size_t, std::size_t> slice(int shard, long step) const;
  long samples(long step) const;  // over every shard

 private:
  std::vector<long> sizes_, sub_;
  long steps_ = 0;
};

// One exchange of per-shard results: a gradient of `floats` floats and `sums` doubles per shard.
// A rank fills the records of its shards that had samples; exchange() sums the filled records of
// every rank along the tree: a range of shards splits at its middle (rounded down), an empty shard
// is left out. With N a power of two the ranks' blocks are subtrees: each rank sums its block, and
// log2 N rounds of pairwise exchange (recursive doubling) add the blocks, one record sent per round.
// Otherwise every rank gathers every record and sums the whole tree. Both give the same bits.
class ShardExchange {
 public:
  ShardExchange(Collective& c, const ShardPlan& plan, std::size_t floats, int sums);
  // Local shard j's result: its gradient (`floats` floats, none when 0) and its sums. A record not
  // put since the last exchange is an empty shard's.
  void put(int local_shard, std::span<const float> grad, std::span<const double> sums);
  void put(int local_shard, std::span<const float> grad, std::initializer_list<double> sums) {
    put(local_shard, grad, std::span<const double>(sums.begin(), sums.size()));
  }
  // Writes the tree's sum of the filled records into grad (zeros when none) and sums; true when
  // any rank passed stop = true. Every rank gets the same.
  bool exchange(bool stop, float* grad, double* sums);
  // What one exchange sends from each rank.
  std::size_t bytes_sent_per_rank() const;
  std::size_t record_bytes() const { return record_; }

 private:
  std::uint8_t* record(std::vector<std::uint8_t>& buf, int i) {
    return buf.data() + record_ * static_cast<std::size_t>(i);
  }
  std::size_t grad_offset() const;  // of the floats in a record, after the header and the sums
  // Adds record b into record a (both of this layout); an empty one is left out.
  void combine(std::uint8_t* a, const std::uint8_t* b) const;
  // Sums records [lo, hi) of buf into record lo, along the tree.
  void tree_sum(std::vector<std::uint8_t>& buf, int lo, int hi);
  bool recursive_doubling() const;
  Collective& c_;
  ShardPlan plan_;
  std::size_t floats_;
  int sums_;
  std::size_t record_;  // header (filled, stop), sums, floats
  std::vector<std::uint8_t> send_, recv_;
};

// The shuffles of the local shards' frame lists: shard s's generator is seeded base + s x a large
// odd constant, so shard 0's is the classic run's (seeded `base`).
std::vector<std::mt19937_64> shard_shuffles(const ShardPlan& plan, std::uint64_t base);

// `count` sums over every rank's shards, added along the tree: fill(j, out) writes local shard j's
// `count` values and returns false for a shard with nothing to add. Every rank gets the same.
std::vector<double> sum_over_shards(Collective& c, const ShardPlan& plan, int count,
                                    const std::function<bool(int local_shard, double* out)>& fill);

}  // namespace gd
