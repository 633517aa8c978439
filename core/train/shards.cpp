#include "core/train/shards.hpp"

#include <algorithm>
#include <cstring>

#include "core/nn/check.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace {
constexpr std::size_t kHeader = 16;  // filled and stop flags, padded so the sums stay aligned

struct RecordHeader {
  std::int32_t filled, stop;
};
}  // namespace

ShardPlan ShardPlan::make(int shards, const Collective& c, int batch, const char* option) {
  ShardPlan p{shards, c.size(), c.rank()};
  if (shards < 1 || shards % c.size() != 0)
    throw InputError("", 0, option,
                     "expected a multiple of the number of processes (" + std::to_string(c.size()) + "), found " +
                         std::to_string(shards));
  if (shards > batch)
    throw InputError(
        "", 0, option,
        "expected at most the batch size (" + std::to_string(batch) + ") shards, found " + std::to_string(shards));
  return p;
}

std::vector<std::vector<std::size_t>> split_by_shard(const PreparedFrames& frames, std::span<const std::size_t> indices,
                                                     const ShardPlan& plan) {
  std::vector<std::vector<std::size_t>> out(static_cast<std::size_t>(plan.local()));
  for (std::size_t i : indices) {
    const int s = plan.shard_of(frames.refs()[i].key) - plan.first();
    if (s >= 0 && s < plan.local()) out[static_cast<std::size_t>(s)].push_back(i);
  }
  return out;
}

std::vector<long> gather_counts(Collective& c, const ShardPlan& plan, std::span<const long> local, int categories) {
  std::vector<std::int64_t> send(local.begin(), local.end());
  send.resize(static_cast<std::size_t>(plan.local() * categories), 0);
  std::vector<std::int64_t> all(send.size() * static_cast<std::size_t>(c.size()));
  c.allgather(send.data(), send.size() * sizeof(std::int64_t), all.data());
  return {all.begin(), all.end()};
}

ShardSteps::ShardSteps(const ShardPlan& plan, int batch, std::vector<long> sizes) : sizes_(std::move(sizes)) {
  for (int s = 0; s < plan.shards; ++s) {
    const long b = plan.sub_batch(s, batch);
    sub_.push_back(b);
    steps_ = std::max(steps_, (sizes_[static_cast<std::size_t>(s)] + b - 1) / b);
  }
}

std::pair<std::size_t, std::size_t> ShardSteps::slice(int shard, long step) const {
  const long size = sizes_[static_cast<std::size_t>(shard)], b = sub_[static_cast<std::size_t>(shard)];
  return {static_cast<std::size_t>(std::min(size, step * b)), static_cast<std::size_t>(std::min(size, (step + 1) * b))};
}

long ShardSteps::samples(long step) const {
  long n = 0;
  for (std::size_t s = 0; s < sizes_.size(); ++s) {
    auto [a, b] = slice(static_cast<int>(s), step);
    n += static_cast<long>(b - a);
  }
  return n;
}

ShardExchange::ShardExchange(Collective& c, const ShardPlan& plan, std::size_t floats, int sums)
    : c_(c), plan_(plan), floats_(floats), sums_(sums) {
  record_ = kHeader + sizeof(double) * static_cast<std::size_t>(sums) + sizeof(float) * floats;
  record_ = (record_ + 15) / 16 * 16;
  send_.assign(record_ * static_cast<std::size_t>(plan.local()), 0);
  recv_.assign(record_ * static_cast<std::size_t>(recursive_doubling() ? 1 : plan.shards), 0);
}

bool ShardExchange::recursive_doubling() const { return (plan_.ranks & (plan_.ranks - 1)) == 0; }

std::size_t ShardExchange::bytes_sent_per_rank() const {
  if (plan_.ranks == 1) return 0;
  if (!recursive_doubling()) return send_.size();
  int rounds = 0;
  for (int bit = 1; bit < plan_.ranks; bit <<= 1) ++rounds;
  return record_ * static_cast<std::size_t>(rounds);
}

std::size_t ShardExchange::grad_offset() const { return kHeader + sizeof(double) * static_cast<std::size_t>(sums_); }

void ShardExchange::put(int i, std::span<const float> grad, std::span<const double> sums) {
  GD_CHECK(grad.size() == floats_ && sums.size() == static_cast<std::size_t>(sums_), "shard record size");
  std::uint8_t* r = record(send_, i);
  std::copy(sums.begin(), sums.end(), reinterpret_cast<double*>(r + kHeader));
  if (floats_) std::memcpy(r + grad_offset(), grad.data(), sizeof(float) * floats_);
  reinterpret_cast<RecordHeader*>(r)->filled = 1;
}

void ShardExchange::combine(std::uint8_t* a, const std::uint8_t* b) const {
  auto* ha = reinterpret_cast<RecordHeader*>(a);
  const auto* hb = reinterpret_cast<const RecordHeader*>(b);
  ha->stop = ha->stop || hb->stop;
  if (!hb->filled) return;
  if (!ha->filled) {
    // Copied, not added to zeros: a run of one shard keeps its gradient bit for bit (-0 included).
    std::memcpy(a + kHeader, b + kHeader, record_ - kHeader);
    ha->filled = 1;
    return;
  }
  auto* sa = reinterpret_cast<double*>(a + kHeader);
  const auto* sb = reinterpret_cast<const double*>(b + kHeader);
  for (int k = 0; k < sums_; ++k) sa[k] += sb[k];
  auto* ga = reinterpret_cast<float*>(a + grad_offset());
  const auto* gb = reinterpret_cast<const float*>(b + grad_offset());
  for (std::size_t k = 0; k < floats_; ++k) ga[k] += gb[k];
}

void ShardExchange::tree_sum(std::vector<std::uint8_t>& buf, int lo, int hi) {
  if (hi - lo < 2) return;
  const int mid = lo + (hi - lo) / 2;
  tree_sum(buf, lo, mid);
  tree_sum(buf, mid, hi);
  combine(record(buf, lo), record(buf, mid));
}

bool ShardExchange::exchange(bool stop, float* grad, double* sums) {
  for (int i = 0; i < plan_.local(); ++i) reinterpret_cast<RecordHeader*>(record(send_, i))->stop = stop;
  std::uint8_t* root = nullptr;
  if (recursive_doubling()) {
    // The ranks' blocks are the subtrees below the top log2 N levels: each rank sums its own, then
    // round by round holds the subtree over 2, 4, ... ranks, adding its partner's neighbour subtree.
    tree_sum(send_, 0, plan_.local());
    root = record(send_, 0);
    for (int bit = 1; bit < plan_.ranks; bit <<= 1) {
      c_.sendrecv(plan_.rank ^ bit, root, record_, recv_.data());
      combine(root, recv_.data());  // a + b == b + a in floats: both partners get the same bits
    }
  } else {
    c_.allgather(send_.data(), send_.size(), recv_.data());
    tree_sum(recv_, 0, plan_.shards);
    root = record(recv_, 0);
  }
  const auto* h = reinterpret_cast<const RecordHeader*>(root);
  const bool any_stop = h->stop;
  if (h->filled) {
    std::copy_n(reinterpret_cast<const double*>(root + kHeader), sums_, sums);
    if (floats_) std::memcpy(grad, root + grad_offset(), sizeof(float) * floats_);
  } else {
    std::fill(sums, sums + sums_, 0.0);
    if (floats_) std::memset(grad, 0, sizeof(float) * floats_);
  }
  for (int i = 0; i < plan_.local(); ++i) *reinterpret_cast<RecordHeader*>(record(send_, i)) = {0, 0};
  return any_stop;
}

std::vector<std::mt19937_64> shard_shuffles(const ShardPlan& plan, std::uint64_t base) {
  std::vector<std::mt19937_64> out;
  for (int j = 0; j < plan.local(); ++j)
    out.emplace_back(base + static_cast<std::uint64_t>(plan.first() + j) * 0x9E3779B97F4A7C15ull);
  return out;
}

std::vector<double> sum_over_shards(Collective& c, const ShardPlan& plan, int count,
                                    const std::function<bool(int, double*)>& fill) {
  ShardExchange ex(c, plan, 0, count);
  std::vector<double> values(static_cast<std::size_t>(count));
  for (int j = 0; j < plan.local(); ++j) {
    std::fill(values.begin(), values.end(), 0.0);
    if (fill(j, values.data())) ex.put(j, {}, values);
  }
  ex.exchange(false, nullptr, values.data());
  return values;
}

}  // namespace gd
