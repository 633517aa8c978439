// The processes of a training command: this one alone, or the ranks of an MPI job when mpirun
// started it (docs/training.md, "Several processes"). Rank 0 speaks for the run: it prints the
// progress and the result and writes the model; a rank that fails says which it is and why, and
// stops every rank.
#pragma once
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/train/shards.hpp"
#include "core/util/problem.hpp"

namespace gd::app {

// True when an MPI launcher (mpirun, mpiexec, srun with PMIx) started this process.
bool launched_by_mpi();
bool built_with_mpi();

// Runs `body` on the processes of the run: MPI's ranks when launched by mpirun (MPI is initialised
// here and finalised after), else this process alone. Failures print as guarded() does, with the
// rank named; with several ranks a failing one ends them all (MPI_Abort), so none waits forever.
int run_on_processes(const std::string& command, const std::function<int(Collective&)>& body);

// The shard plan of a training command: --shards K (`requested`, 0 when not given) or, by default,
// 1 without mpirun (the classic run) and under mpirun 8, or the smallest multiple of the processes
// above 8, so that 1, 2, 4 or 8 processes give one model. Throws InputError as ShardPlan::make.
ShardPlan shard_plan(const Collective& c, int requested, int batch);
// --shards' help, the same for train and gaze train.
extern const char* const shards_help;
// "  2 processes, 8 shards of each batch (4 per process; ...)" on stderr when there is more than
// one of either; nothing for the classic run.
void say_processes(const Collective& c, const ShardPlan& plan);
// The result's "processes" object (count, shards, bytes sent per rank per step), or null for the
// classic run.
nlohmann::json processes_json(const Collective& c, const ShardPlan& plan, std::size_t bytes_sent_per_step);

// Every rank's sum of `values`, element by element, in rank order (the same on every rank).
std::vector<long> sum_over_ranks(Collective& c, std::vector<long> values);
std::vector<double> sum_doubles_over_ranks(Collective& c, std::vector<double> values);
// Rank 0 prints its problems and then each other rank's that it did not have, once, named by rank;
// the others print nothing. Every rank must call it.
void print_problems_of_ranks(Collective& c, const Problems& problems);
// True on every rank when any rank passed true.
bool any_rank(Collective& c, bool value);
// Throws InputError on a rank whose `value` (e.g. the hash of the data it read) is not rank 0's,
// naming `what` and both values; every rank must call it. A rank with the wrong data would
// otherwise train its shards of another dataset and the model would silently mix the two.
void require_rank0_value(Collective& c, const std::string& what, const std::string& value);

}  // namespace gd::app
