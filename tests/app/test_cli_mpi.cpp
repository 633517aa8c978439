// `mpirun -np N gazedrop train` and `gaze train` as a cluster user runs them (docs/training.md,
// "Several processes"): the same model file as one process with the same shards, byte for byte; a
// rank that cannot read its data or is killed stops every rank with a message; a SIGINT on any rank
// stops all of them and keeps the best epoch. Skipped in a build without MPI.
#include <gtest/gtest.h>

#include "app/processes.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::contains;
using test::gazedrop;
using test::q;

// As CI runs it: as root, two ranks on a 2-core machine; `timeout` turns a hang into a failure. A
// sanitizer build's leak check would report MPI's own allocations at exit. Shared memory without
// single-copy (CMA): a container that forbids ptrace between processes makes CMA fail.
std::string mpirun(const std::string& ranks) {
  return "ASAN_OPTIONS=detect_leaks=0 OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 120 mpirun "
         "--allow-run-as-root --oversubscribe " +
         ranks;
}
std::string gazedrop_bin() { return std::string(GAZEDROP_BIN); }

struct CliMpiTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  void SetUp() override {
    if (!app::built_with_mpi()) GTEST_SKIP() << "built without MPI (GAZEDROP_MPI off)";
    ASSERT_EQ(test::run("command -v mpirun").exit_code, 0) << "built with MPI, but no mpirun on PATH (openmpi-bin)";
    fixture::FixtureOptions o;
    o.frames = 60;
    o.overtake = {{20, 40}};
    fixture::write_fixture_dataset(ds, o);
  }
  std::string train_args(const fs::path& out, const std::string& more = "") const {
    return " train " + q(ds) + " --epochs 2 --batch 16 --threads 1 --min-overtake-frames 15 --out " + q(out) + more;
  }
};

TEST_F(CliMpiTest, TwoAndFourProcessesWriteTheSingleProcessModelByteForByte) {
  // Under mpirun the default is 8 shards; one process gives the same model with --shards 8.
  auto one = gazedrop(train_args(tmp / "one.gdm", " --shards 8"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  auto two = test::run(mpirun("-np 2 ") + gazedrop_bin() + train_args(tmp / "two.gdm"));
  ASSERT_EQ(two.exit_code, 0) << two.out << two.err;
  EXPECT_TRUE(contains(two.err, "2 processes, 8 shards of each batch (4 per process")) << two.err;
  // Rank 0 alone speaks: one result, one line per epoch.
  EXPECT_EQ(two.out.find("wrote"), two.out.rfind("wrote")) << two.out;
  EXPECT_EQ(two.err.find("follow   epoch  2/2"), two.err.rfind("follow   epoch  2/2")) << two.err;
  EXPECT_EQ(test::read_text(tmp / "one.gdm"), test::read_text(tmp / "two.gdm"));
  auto four = test::run(mpirun("-np 4 ") + gazedrop_bin() + train_args(tmp / "four.gdm"));
  ASSERT_EQ(four.exit_code, 0) << four.out << four.err;
  EXPECT_EQ(test::read_text(tmp / "one.gdm"), test::read_text(tmp / "four.gdm"));
  // And the counts it prints are the whole run's, not rank 0's share.
  EXPECT_EQ(one.out.substr(one.out.find("follow:")), two.out.substr(two.out.find("follow:")));
}

TEST_F(CliMpiTest, TwoProcessesWriteTheSingleProcessGazeModel) {
  const std::string args = " --epochs 1 --batch 8 --size 64x32 --widths 4,6,8,8,8 --threads 1 --shards 2 --out ";
  auto one = gazedrop("gaze train " + q(ds) + args + q(tmp / "g1.gdm"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  auto two = test::run(mpirun("-np 2 ") + gazedrop_bin() + " gaze train " + q(ds) + args + q(tmp / "g2.gdm"));
  ASSERT_EQ(two.exit_code, 0) << two.out << two.err;
  EXPECT_EQ(test::read_text(tmp / "g1.gdm"), test::read_text(tmp / "g2.gdm"));
}

TEST_F(CliMpiTest, ARankThatCannotReadItsDataStopsEveryRankAndSaysWhich) {
  // MPMD: rank 1 is given a dataset that is not there.
  auto r = test::run(mpirun("-np 1 ") + gazedrop_bin() + train_args(tmp / "m.gdm") + " : -np 1 " + gazedrop_bin() +
                     " train " + q(tmp / "missing") + " --epochs 2 --batch 16 --out " + q(tmp / "m.gdm"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 124) << "timed out: a rank waited for ever";
  EXPECT_TRUE(contains(r.err, "gazedrop train: rank 1 of 2: cannot go on; stopping every process")) << r.err;
  EXPECT_TRUE(contains(r.err, (tmp / "missing").string())) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "m.gdm"));
}

TEST_F(CliMpiTest, ARankThatReadsAnotherDatasetStopsEveryRank) {
  // Rank 1's copy of the dataset has one overtake segment fewer: a node without the shared path.
  fixture::FixtureOptions o;
  o.frames = 60;
  fixture::write_fixture_dataset(tmp / "other", o);
  auto r = test::run(mpirun("-np 1 ") + gazedrop_bin() + train_args(tmp / "m.gdm") + " : -np 1 " + gazedrop_bin() +
                     " train " + q(tmp / "other") +
                     " --epochs 2 --batch 16 --threads 1 --min-overtake-frames 15 --out " + q(tmp / "m.gdm"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.exit_code, 124) << "timed out: a rank waited for ever";
  EXPECT_TRUE(contains(r.err, "rank 1 of 2: cannot go on")) << r.err;
  EXPECT_TRUE(contains(r.err, "data and label hash: expected rank 0's")) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "m.gdm"));
}

// A shell line that starts two ranks of a long training into `out` (rank 1 marked by its own
// --out) and, once rank 0 has saved a first epoch, sends `signal` to rank 1 alone: the process whose
// command line names rank1_out (this test's; other tests run their own mpirun beside it) and whose
// environment says MPI rank 1 (not mpirun itself). The wait also ends when mpirun does.
std::string signal_rank_one(const fs::path& ds, const fs::path& out, const fs::path& rank1_out,
                            const std::string& signal) {
  auto rank = [&](const fs::path& o) {
    return gazedrop_bin() + " train " + q(ds) + " --epochs 1000 --batch 16 --threads 1 --out " + q(o);
  };
  const std::string line = mpirun("-np 1 ") + rank(out) + " : -np 1 " + rank(rank1_out) + " & m=$!; while [ ! -f " +
                           q(out) +
                           " ] && kill -0 $m 2>/dev/null; do sleep 0.05; done; "
                           "for p in $(pgrep -f " +
                           q(rank1_out) +
                           "); do "
                           "tr '\\0' '\\n' < /proc/$p/environ 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=1 && kill -" +
                           signal + " $p; done; wait $m; echo rc=$?";
  return "sh -c " + test::shell_quote(line);
}

TEST_F(CliMpiTest, SigintOnOneRankStopsEveryRankAndKeepsTheBestEpoch) {
  const fs::path out = tmp / "m.gdm";
  auto r = test::run(signal_rank_one(ds, out, tmp / "rank1.gdm", "INT"));
  EXPECT_TRUE(contains(r.out, "rc=1")) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "interrupted; " + out.string() + " holds the best epoch so far")) << r.err;
  EXPECT_FALSE(contains(r.err, "epoch 1000/1000")) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "rank1.gdm"));  // only rank 0 writes
  auto e = gazedrop("eval " + q(ds) + " --model " + q(out) + " --json");
  EXPECT_EQ(e.exit_code, 0) << e.err;
}

TEST_F(CliMpiTest, AKilledRankStopsEveryRankAndTheModelStaysWhole) {
  const fs::path out = tmp / "m.gdm";
  auto r = test::run(signal_rank_one(ds, out, tmp / "rank1.gdm", "KILL"));
  EXPECT_FALSE(contains(r.out, "rc=0")) << r.out << r.err;
  EXPECT_FALSE(contains(r.out, "rc=124")) << "timed out: rank 0 waited for ever\n" << r.err;
  EXPECT_TRUE(contains(r.err, "signal 9") || contains(r.err, "Killed")) << r.err;  // mpirun names the rank
  auto e = gazedrop("eval " + q(ds) + " --model " + q(out) + " --json");
  EXPECT_EQ(e.exit_code, 0) << e.err;
}

}  // namespace
