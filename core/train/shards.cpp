#include "core/train/shards.hpp"

#include <algorithm>
#include <cstring>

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
  recv_.assign(record_ * static_cast<std::size_t>(plan.shards), 0);
}

float* ShardExchange::grad(int i) {
  return reinterpret_cast<float*>(record(send_, i) + kHeader + sizeof(double) * static_cast<std::size_t>(sums_));
}

double* ShardExchange::sums(int i) { return reinterpret_cast<double*>(record(send_, i) + kHeader); }

void ShardExchange::fill(int i) { reinterpret_cast<RecordHeader*>(record(send_, i))->filled = 1; }

bool ShardExchange::exchange(bool stop, float* grad, double* sums) {
  for (int i = 0; i < plan_.local(); ++i) reinterpret_cast<RecordHeader*>(record(send_, i))->stop = stop;
  c_.allgather(send_.data(), send_.size(), recv_.data());
  bool any_stop = false, first = true;
  std::fill(sums, sums + sums_, 0.0);
  for (int s = 0; s < plan_.shards; ++s) {
    const std::uint8_t* r = record(recv_, s);
    const auto* h = reinterpret_cast<const RecordHeader*>(r);
    any_stop = any_stop || h->stop;
    if (!h->filled) continue;
    const auto* rs = reinterpret_cast<const double*>(r + kHeader);
    const auto* rg = reinterpret_cast<const float*>(r + kHeader + sizeof(double) * static_cast<std::size_t>(sums_));
    // Shard order, the first record copied: a run of one shard gets its gradient bit for bit.
    if (first) {
      if (floats_) std::memcpy(grad, rg, sizeof(float) * floats_);
      std::copy(rs, rs + sums_, sums);
      first = false;
    } else {
      for (std::size_t k = 0; k < floats_; ++k) grad[k] += rg[k];
      for (int k = 0; k < sums_; ++k) sums[k] += rs[k];
    }
  }
  if (first && floats_) std::memset(grad, 0, sizeof(float) * floats_);
  for (int i = 0; i < plan_.local(); ++i) reinterpret_cast<RecordHeader*>(record(send_, i))->filled = 0;
  return any_stop;
}

}  // namespace gd
