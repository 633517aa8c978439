#include "app/processes.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <set>

#include "app/cli_support.hpp"
#include "core/nn/check.hpp"

#ifdef GAZEDROP_WITH_MPI
#include <mpi.h>
#endif

namespace gd::app {

bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "PMI_RANK"})
    if (std::getenv(var)) return true;
  return false;
}

bool built_with_mpi() {
#ifdef GAZEDROP_WITH_MPI
  return true;
#else
  return false;
#endif
}

namespace {

#ifdef GAZEDROP_WITH_MPI
// MPI_COMM_WORLD. Only the main thread calls MPI (the thread pools never do): MPI_THREAD_FUNNELED.
class MpiProcesses final : public Collective {
 public:
  MpiProcesses() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiProcesses() override { MPI_Finalize(); }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void allgather(const void* send, std::size_t bytes, void* recv) override {
    // MPI counts are ints: a record above 2 GiB goes as 1 KiB units (records are multiples of 16 bytes).
    if (bytes <= static_cast<std::size_t>(INT32_MAX)) {
      MPI_Allgather(send, static_cast<int>(bytes), MPI_BYTE, recv, static_cast<int>(bytes), MPI_BYTE, MPI_COMM_WORLD);
      return;
    }
    MPI_Datatype unit;
    MPI_Type_contiguous(1024, MPI_BYTE, &unit);
    MPI_Type_commit(&unit);
    const int count = static_cast<int>((bytes + 1023) / 1024);
    MPI_Allgather(send, count, unit, recv, count, unit, MPI_COMM_WORLD);
    MPI_Type_free(&unit);
  }
  void sendrecv(int partner, const void* send, std::size_t bytes, void* recv) override {
    GD_CHECK(bytes <= static_cast<std::size_t>(INT32_MAX), "an MPI record above 2 GiB");
    MPI_Sendrecv(send, static_cast<int>(bytes), MPI_BYTE, partner, 0, recv, static_cast<int>(bytes), MPI_BYTE, partner,
                 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  }
  [[noreturn]] void abort(int code) override {
    std::cerr.flush();
    MPI_Abort(MPI_COMM_WORLD, code);
    std::_Exit(code);
  }

 private:
  int rank_ = 0, size_ = 1;
};
#endif

std::unique_ptr<Collective> open_processes() {
  if (!launched_by_mpi()) return std::make_unique<SingleProcess>();
#ifdef GAZEDROP_WITH_MPI
  return std::make_unique<MpiProcesses>();
#else
  // Each of N processes would train the whole model alone and all would write the same file.
  const char* n = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (n && std::atoi(n) > 1)
    throw InputError("", 0, "mpirun",
                     "this gazedrop was built without MPI (GAZEDROP_MPI off, or no libopenmpi-dev at build time): "
                     "it cannot train on several processes; rebuild with MPI or run it without mpirun");
  return std::make_unique<SingleProcess>();
#endif
}

}  // namespace

int run_on_processes(const std::string& command, const std::function<int(Collective&)>& body) {
  std::unique_ptr<Collective> procs;
  const int opened = guarded([&] {
    procs = open_processes();
    return exit_ok;
  });
  if (!procs) return opened;
  Collective& c = *procs;
  if (c.size() == 1) return guarded([&] { return body(c); });
  try {
    return body(c);
  } catch (const InputError& e) {
    // Each line in one write: the ranks share mpirun's stderr, and a line written in pieces came out
    // with another rank's line inside it.
    std::cerr << ("gazedrop " + std::string(command) + ": " + c.prefix() + "cannot go on; stopping every process:\n");
    print_problems(e.problems());
  } catch (const std::exception& e) {
    std::cerr << ("gazedrop " + std::string(command) + ": " + c.prefix() + e.what() + "; stopping every process\n");
  }
  c.abort(exit_failed);
  return exit_failed;  // not reached
}

ShardPlan shard_plan(const Collective& c, int requested, int batch) {
  const int n = c.size();
  const int fallback = launched_by_mpi() ? (8 + n - 1) / n * n : 1;
  return ShardPlan::make(requested > 0 ? requested : fallback, c, batch);
}

const char* const shards_help =
    "Cut each batch into K shards, each computed on its own and summed in a fixed order: the model depends on K, "
    "not on the number of processes (default 1; under mpirun 8, or a multiple of the processes; docs/training.md)";

void say_processes(const Collective& c, const ShardPlan& plan) {
  if (c.size() == 1 && plan.shards == 1) return;
  std::cerr << ("  " + std::to_string(c.size()) + " process" + (c.size() > 1 ? "es" : "") + ", " +
                std::to_string(plan.shards) + " shards of each batch (" + std::to_string(plan.local()) +
                " per process; docs/training.md)\n");  // one write, as above
}

nlohmann::json processes_json(const Collective& c, const ShardPlan& plan, std::size_t bytes_sent_per_step) {
  if (c.size() == 1 && plan.shards == 1) return nullptr;
  return {{"count", c.size()}, {"shards", plan.shards}, {"bytes_sent_per_rank_per_step", bytes_sent_per_step}};
}

namespace {
template <class Wire, class T>
std::vector<T> sum_in_rank_order(Collective& c, std::vector<T> values) {
  std::vector<Wire> send(values.begin(), values.end()), all(values.size() * static_cast<std::size_t>(c.size()));
  c.allgather(send.data(), send.size() * sizeof(Wire), all.data());
  std::fill(values.begin(), values.end(), T{});
  for (std::size_t i = 0; i < all.size(); ++i) values[i % values.size()] += static_cast<T>(all[i]);
  return values;
}
}  // namespace

std::vector<long> sum_over_ranks(Collective& c, std::vector<long> values) {
  return sum_in_rank_order<std::int64_t>(c, std::move(values));
}

std::vector<double> sum_doubles_over_ranks(Collective& c, std::vector<double> values) {
  return sum_in_rank_order<double>(c, std::move(values));
}

void require_rank0_value(Collective& c, const std::string& what, const std::string& value) {
  if (c.size() == 1) return;
  constexpr std::size_t width = 128;  // hashes and their like; a longer value is compared by its start
  std::string mine = value.substr(0, width);
  mine.resize(width, '\0');
  std::string all(width * static_cast<std::size_t>(c.size()), '\0');
  c.allgather(mine.data(), width, all.data());
  const std::string rank0 = all.substr(0, width);
  if (mine == rank0) return;
  throw InputError("", 0, what,
                   "expected rank 0's (" + std::string(rank0.c_str()) + "), found " + value +
                       ": every rank must read the same dataset (the same path on a shared file system)");
}

bool any_rank(Collective& c, bool value) { return sum_over_ranks(c, {value ? 1L : 0L})[0] > 0; }

void print_problems_of_ranks(Collective& c, const Problems& problems) {
  const std::vector<std::string> lines = problems.lines();
  if (c.size() == 1) {
    print_problems(problems);
    return;
  }
  // Each rank's lines joined by '\n', padded to the longest rank's length for the equal-sized gather.
  std::string mine;
  for (const auto& l : lines) mine += l + '\n';
  const long longest = [&] {
    std::vector<long> lengths(static_cast<std::size_t>(c.size()), 0);
    lengths[static_cast<std::size_t>(c.rank())] = static_cast<long>(mine.size());
    long m = 0;
    for (long v : sum_over_ranks(c, lengths)) m = std::max(m, v);
    return m;
  }();
  if (longest == 0) return;
  mine.resize(static_cast<std::size_t>(longest), '\0');
  std::string all(static_cast<std::size_t>(longest) * static_cast<std::size_t>(c.size()), '\0');
  c.allgather(mine.data(), mine.size(), all.data());
  if (c.rank() != 0) return;
  std::set<std::string> said;
  for (int r = 0; r < c.size(); ++r) {
    std::string text =
        all.substr(static_cast<std::size_t>(r) * static_cast<std::size_t>(longest), static_cast<std::size_t>(longest));
    text.resize(std::strlen(text.c_str()));
    std::size_t at = 0;
    while (at < text.size()) {
      const std::size_t end = text.find('\n', at);
      const std::string line = text.substr(at, end - at);
      at = end + 1;
      if (said.insert(line).second) std::cerr << (r == 0 ? "" : "rank " + std::to_string(r) + ": ") << line << "\n";
    }
  }
}

}  // namespace gd::app
