// Sharded training (core/train/shards.hpp): the exchange sums the shards' records in shard order
// whatever the number of ranks, the steps cut every shard's list by its sub-batch, and the driving
// and gaze trainers write the same model on 1, 2 or 4 ranks (threads standing in for MPI's
// processes; tests/app/test_cli_mpi.cpp runs mpirun itself).
#include <gtest/gtest.h>

#include <algorithm>
#include <mutex>

#include "core/nn/model_file.hpp"
#include "core/train/gaze_trainer.hpp"
#include "core/train/trainer.hpp"
#include "core/util/fs.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/thread_ranks.hpp"
#include "tests/support/tiny_gaze_net.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// The tree's sum, written again from its definition: a range splits at its middle, rounded down.
float tree_sum(const std::vector<float>& v, std::size_t lo, std::size_t hi) {
  if (hi - lo == 1) return v[lo];
  const std::size_t mid = lo + (hi - lo) / 2;
  return tree_sum(v, lo, mid) + tree_sum(v, mid, hi);
}

// Each rank of `ranks` fills its shards of `values` (one float each) and exchanges; every rank's sum.
std::vector<float> exchanged(const std::vector<float>& values, int ranks) {
  std::mutex m;
  std::vector<float> got;
  test::run_ranks(ranks, [&](Collective& c) {
    const ShardPlan plan = ShardPlan::make(static_cast<int>(values.size()), c, 64);
    ShardExchange ex(c, plan, 1, 1);
    for (int j = 0; j < plan.local(); ++j) {
      const float v = values[static_cast<std::size_t>(plan.first() + j)];
      ex.put(j, {&v, 1}, {static_cast<double>(plan.first() + j)});
    }
    float g = -7;
    double s = -7;
    EXPECT_FALSE(ex.exchange(false, &g, &s));
    EXPECT_EQ(s, static_cast<double>(values.size() * (values.size() - 1) / 2));
    std::lock_guard lock(m);
    got.push_back(g);
  });
  return got;
}

TEST(ShardExchange, SumsAlongTheTreeOnAnyNumberOfRanks) {
  // 1e8 + 1 rounds to 1e8: the tree's (1e8 + 1) + (-1e8 + 1) is 0, the left fold's 1.
  const std::vector<float> four = {1e8f, 1.0f, -1e8f, 1.0f};
  ASSERT_EQ(tree_sum(four, 0, 4), 0.0f);
  for (int ranks : {1, 2, 4}) EXPECT_EQ(exchanged(four, ranks), std::vector<float>(ranks, 0.0f)) << ranks << " ranks";
  // Six shards of every magnitude: 2 ranks double recursively, 3 and 6 gather; the same bits.
  std::vector<float> six;
  for (int i = 0; i < 6; ++i) six.push_back(std::ldexp(1.0f + 0.37f * i, (i * 17) % 40 - 20) * (i % 2 ? -1 : 1));
  const float want = tree_sum(six, 0, 6);
  for (int ranks : {1, 2, 3, 6}) EXPECT_EQ(exchanged(six, ranks), std::vector<float>(ranks, want)) << ranks << " ranks";
}

TEST(ShardExchange, SkipsEmptyShardsAndSpreadsAStop) {
  test::run_ranks(2, [&](Collective& c) {
    const ShardPlan plan = ShardPlan::make(2, c, 8);
    ShardExchange ex(c, plan, 2, 0);
    if (c.rank() == 1) {  // only shard 1 has samples; rank 1 asks to stop
      const float g[2] = {3, -0.0f};
      ex.put(0, g, {});
    }
    float g[2] = {9, 9};
    EXPECT_TRUE(ex.exchange(c.rank() == 1, g, nullptr));
    EXPECT_EQ(g[0], 3.0f);
    EXPECT_TRUE(std::signbit(g[1]));  // copied, not added to a zero of an empty shard
    // Records start empty again: nothing filled gives zeros and no stop.
    EXPECT_FALSE(ex.exchange(false, g, nullptr));
    EXPECT_EQ(g[0], 0.0f);
  });
}

TEST(ShardSteps, EachShardGivesItsSubBatchUntilTheLongestEnds) {
  SingleProcess alone;
  ShardPlan plan = ShardPlan::make(3, alone, 8);
  EXPECT_EQ(plan.sub_batch(0, 8), 2);  // 8 cut at 8/3 and 16/3: 2, 3, 3
  EXPECT_EQ(plan.sub_batch(1, 8), 3);
  EXPECT_EQ(plan.sub_batch(2, 8), 3);
  ShardSteps steps(plan, 8, {5, 3, 10});
  EXPECT_EQ(steps.steps(), 4);  // shard 2: 10 frames at 3 per step
  EXPECT_EQ(steps.slice(0, 2), std::make_pair(std::size_t{4}, std::size_t{5}));
  EXPECT_EQ(steps.slice(1, 1), std::make_pair(std::size_t{3}, std::size_t{3}));
  EXPECT_EQ(steps.samples(0), 8);
  EXPECT_EQ(steps.samples(3), 1);
  SingleProcess one;
  ShardSteps classic(ShardPlan::make(1, one, 16), 16, {40});
  EXPECT_EQ(classic.steps(), 3);
  EXPECT_EQ(classic.slice(0, 2), std::make_pair(std::size_t{32}, std::size_t{40}));
}

TEST(ShardPlan, RefusesShardsThatTheRanksDoNotDivideOrAboveTheBatch) {
  test::run_ranks(2, [&](Collective& c) {
    EXPECT_THROW(ShardPlan::make(3, c, 16), InputError);
    EXPECT_THROW(ShardPlan::make(32, c, 16), InputError);
    try {
      ShardPlan::make(3, c, 16);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--shards"), std::string::npos) << e.what();
    }
  });
}

std::vector<std::uint8_t> tensors_of(const fs::path& model) {
  nn::ModelFile f = nn::ModelFile::read(model);
  std::vector<std::uint8_t> out;
  for (const auto& t : f.tensors()) {
    std::vector<float> v(t.count);
    f.copy_values(t, v.data());
    const auto* b = reinterpret_cast<const std::uint8_t*>(v.data());
    out.insert(out.end(), b, b + v.size() * sizeof(float));
  }
  return out;
}

struct ShardedTrainingTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 60;
    o.overtake = {{20, 40}};
    fixture::write_fixture_drive(ds / "T1_01", o);
    fixture::write_fixture_drive(ds / "T1_02", o);
  }
  // Trains with `shards` on `ranks` threads; returns rank 0's model file and each rank's frame count.
  fs::path train(int shards, int ranks, std::vector<std::size_t>* prepared = nullptr) {
    const fs::path out = tmp / ("m_" + std::to_string(shards) + "_" + std::to_string(ranks) + ".gdm");
    std::mutex m;
    if (prepared) prepared->assign(static_cast<std::size_t>(ranks), 0);
    test::run_ranks(ranks, [&](Collective& c) {
      Problems p;
      TrainingSetOptions so;
      so.test_frames = false;
      so.threads = 1;
      so.shards = ShardPlan::make(shards, c, 16);
      TrainingSet data = TrainingSet::open(ds, so, p);
      TrainOptions o;
      o.epochs = 2;
      o.batch = 16;
      o.threads = 1;
      o.min_overtake_frames = 15;
      o.out = out;
      o.collective = &c;
      TrainResult r = train_driving_model(data, o, nullptr);
      std::lock_guard lock(m);
      EXPECT_TRUE(r.follow.trained && r.overtake.trained);
      EXPECT_EQ(r.follow.train_frames, 40);  // every rank knows the whole run's counts (T1_01 outside 20..40)
      if (prepared) (*prepared)[static_cast<std::size_t>(c.rank())] = data.frames().size();
    });
    return out;
  }
};

TEST_F(ShardedTrainingTest, OneTwoAndFourRanksWriteTheSameDrivingModel) {
  std::vector<std::size_t> prepared;
  const auto one = tensors_of(train(4, 1)), two = tensors_of(train(4, 2)), four = tensors_of(train(4, 4, &prepared));
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, four);
  // Each of 4 ranks prepared a quarter of the 120 frames, give or take the rounding.
  for (std::size_t n : prepared) EXPECT_EQ(n, 30u);
  // The model follows the shards: one shard is another model (the classic run).
  EXPECT_NE(tensors_of(train(1, 1)), one);
  // Every rank was given the same --out; the files are whole, with no temporary left beside them.
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path())) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"ds", "m_1_1.gdm", "m_4_1.gdm", "m_4_2.gdm", "m_4_4.gdm"}));
}

TEST(ShardedGazeTraining, OneAndTwoRanksWriteTheSameGazeModelWithTheGan) {
  test::TempDir tmp;
  fixture::write_fixture_dataset(tmp / "ds", {}, 2);
  auto train = [&](int ranks) {
    const fs::path out = tmp / ("g" + std::to_string(ranks) + ".gdm");
    test::run_ranks(ranks, [&](Collective& c) {
      Problems p;
      GazeTrainingData data = GazeTrainingData::open(tmp / "ds", test::tiny_gaze_config(), {}, p, nullptr, nullptr, 1,
                                                     ShardPlan::make(2, c, 8));
      GazeTrainOptions o;
      o.config = test::tiny_gaze_config();
      o.epochs = 2;
      o.batch = 8;
      o.threads = 1;
      o.out = out;
      o.collective = &c;
      GazeTrainResult r = train_gaze_network(data, o, nullptr);
      EXPECT_TRUE(r.saved);
    });
    return tensors_of(out);
  };
  EXPECT_EQ(train(1), train(2));
}

}  // namespace
