// Training end to end on small fixture drives: it learns, it is deterministic, the overtake network
// is skipped below the threshold, --init fine-tunes, a cancel keeps the last good checkpoint.
#include <gtest/gtest.h>

#include "core/nn/model_file.hpp"
#include "core/train/trainer.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

struct TrainerTest : ::testing::Test {
  test::TempDir tmp;
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 60;
    o.overtake = {{20, 40}};
    fixture::write_fixture_drive(tmp / "ds" / "T1_01", o);
    fixture::write_fixture_drive(tmp / "ds" / "T1_02", o);
  }
  TrainingSet data(nn::DropoutVariant v = nn::DropoutVariant::real) {
    Problems p;
    TrainingSetOptions so;
    so.variant = v;
    so.test_frames = false;
    return TrainingSet::open(tmp / "ds", so, p);
  }
  TrainOptions options(const std::string& out) {
    TrainOptions o;
    o.epochs = 3;
    o.batch = 16;
    o.out = tmp / out;
    o.min_overtake_frames = 15;
    return o;
  }
};

// Every tensor of two model files, value for value.
void expect_same_tensors(const fs::path& a, const fs::path& b) {
  nn::ModelFile fa = nn::ModelFile::read(a), fb = nn::ModelFile::read(b);
  ASSERT_EQ(fa.tensors().size(), fb.tensors().size());
  for (std::size_t i = 0; i < fa.tensors().size(); ++i) {
    std::vector<float> x(fa.tensors()[i].count), y(fb.tensors()[i].count);
    fa.copy_values(fa.tensors()[i], x.data());
    fb.copy_values(fb.tensors()[i], y.data());
    ASSERT_EQ(x, y) << fa.tensors()[i].name;
  }
}

TEST_F(TrainerTest, LearnsAndKeepsTheBestEpoch) {
  TrainingSet d = data();
  TrainOptions o = options("m.gdm");
  o.epochs = 6;
  std::vector<TrainProgress> epochs;
  TrainResult r = train_driving_model(d, o, [&](const TrainProgress& p) {
    if (p.epoch_end) epochs.push_back(p);
  });
  ASSERT_TRUE(r.follow.trained);
  ASSERT_TRUE(r.overtake.trained);
  EXPECT_EQ(r.follow.train_frames, 40);  // T1_01 outside 20..39; T1_02 is the held-out trial
  EXPECT_EQ(r.follow.val_frames, 40);
  EXPECT_LT(r.follow.best_val_mae, r.follow.initial_val_mae) << "training did not reduce the validation error";
  double best = INFINITY;
  for (const auto& p : epochs)
    if (p.network == "follow") best = std::min(best, p.val_mae);
  EXPECT_DOUBLE_EQ(r.follow.best_val_mae, best);
  // The file holds the best weights: its validation MAE is the best epoch's.
  nn::ThreadPool pool(1);
  nn::DrivingModel m = nn::load_driving_model(o.out, pool);
  EXPECT_EQ(m.info.follow.status, nn::NetworkStatus::trained);
  EXPECT_EQ(m.info.variant, nn::DropoutVariant::real);
  EXPECT_EQ(m.info.label_hash, d.label_hash());
  auto val = d.frames().select(SampleSplit::val, NetworkKind::follow);
  EXPECT_NEAR(validation_mae(*m.follow, d.frames(), val, o.dp), r.follow.best_val_mae, 1e-5);
  EXPECT_EQ(m.info.metrics["follow"]["best_epoch"], r.follow.best_epoch);
}

TEST_F(TrainerTest, SameSeedSameModel) {
  TrainingSet d = data();
  TrainOptions a = options("a.gdm"), b = options("b.gdm");
  a.epochs = b.epochs = 2;
  train_driving_model(d, a, nullptr);
  train_driving_model(d, b, nullptr);
  expect_same_tensors(a.out, b.out);
  nn::ModelFile fa = nn::ModelFile::read(a.out);
  TrainOptions c = options("c.gdm");
  c.epochs = 2;
  c.seed = 2;
  train_driving_model(d, c, nullptr);
  nn::ModelFile fc = nn::ModelFile::read(c.out);
  std::vector<float> x(fa.tensors()[0].count), z(fc.tensors()[0].count);
  fa.copy_values(fa.tensors()[0], x.data());
  fc.copy_values(fc.tensors()[0], z.data());
  EXPECT_NE(x, z);
}

// The batches are built on the network's pool (augmentation and keep maps per sample): the model
// is the same, byte for byte, on 1 thread and on 3.
TEST_F(TrainerTest, TheThreadCountDoesNotChangeTheModel) {
  TrainingSet d = data();
  TrainOptions a = options("t1.gdm"), b = options("t3.gdm");
  a.epochs = b.epochs = 2;
  a.threads = 1;
  b.threads = 3;
  ASSERT_TRUE(a.augment);
  train_driving_model(d, a, nullptr);
  train_driving_model(d, b, nullptr);
  expect_same_tensors(a.out, b.out);
}

TEST_F(TrainerTest, TooFewOvertakeFramesLeavesTheOvertakeNetworkOut) {
  TrainingSet d = data();
  TrainOptions o = options("m.gdm");
  o.min_overtake_frames = 200;
  o.epochs = 1;
  TrainResult r = train_driving_model(d, o, nullptr);
  EXPECT_FALSE(r.overtake.trained);
  EXPECT_NE(r.overtake.note.find("20 overtake frames < 200"), std::string::npos) << r.overtake.note;
  nn::ThreadPool pool(1);
  Problems warnings;
  nn::DrivingModel m = nn::load_driving_model(o.out, pool, &warnings);
  EXPECT_TRUE(m.overtake_served_by_follow());
  EXPECT_EQ(m.info.overtake.status, nn::NetworkStatus::not_trained);
  EXPECT_FALSE(warnings.empty());
}

// A new overtake network starts from the trained follow network: with steps too small to move a
// weight (lr 1e-30), the two networks come out equal; started from scratch they differ.
TEST_F(TrainerTest, TheOvertakeNetworkStartsFromTheFollowNetwork) {
  TrainingSet d = data();
  nn::ThreadPool pool(1);
  for (bool from_follow : {true, false}) {
    TrainOptions o = options(from_follow ? "follow.gdm" : "scratch.gdm");
    o.epochs = 1;
    o.learning_rate = 1e-30f;
    o.overtake_from_follow = from_follow;
    TrainResult r = train_driving_model(d, o, nullptr);
    ASSERT_TRUE(r.overtake.trained);
    nn::DrivingModel m = nn::load_driving_model(o.out, pool);
    ASSERT_TRUE(m.overtake);
    const auto f = m.follow->parameters().values(), v = m.overtake->parameters().values();
    ASSERT_EQ(f.size(), v.size());
    double most = 0;  // the largest difference between a follow and an overtake weight
    for (std::size_t i = 0; i < f.size(); ++i) most = std::max(most, static_cast<double>(std::fabs(f[i] - v[i])));
    if (from_follow)
      EXPECT_LT(most, 1e-20);  // a weight at 0 can still take a step of 1e-30
    else
      EXPECT_GT(most, 0.01);
    EXPECT_EQ(m.info.training.value("overtake_start", ""), from_follow ? "follow" : "scratch");
  }
}

TEST_F(TrainerTest, InitFineTunesFromTheGivenModel) {
  TrainingSet d = data();
  TrainOptions o = options("first.gdm");
  train_driving_model(d, o, nullptr);
  TrainOptions f = options("second.gdm");
  f.init = o.out;
  f.epochs = 1;
  TrainResult r = train_driving_model(d, f, nullptr);
  // Fine-tuning starts from the first model: its initial error is the first model's best.
  nn::ThreadPool pool(1);
  nn::DrivingModel first = nn::load_driving_model(o.out, pool);
  auto val = d.frames().select(SampleSplit::val, NetworkKind::follow);
  EXPECT_NEAR(r.follow.initial_val_mae, validation_mae(*first.follow, d.frames(), val, o.dp), 1e-6);
}

TEST_F(TrainerTest, FineTuningNeverEndsWorseThanItStarted) {
  TrainingSet d = data();
  TrainOptions o = options("first.gdm");
  o.epochs = 4;
  train_driving_model(d, o, nullptr);
  TrainOptions f = options("wild.gdm");
  f.init = o.out;
  f.epochs = 2;
  f.learning_rate = 5.0f;  // steps far too large: every epoch is worse than the start
  TrainResult r = train_driving_model(d, f, nullptr);
  EXPECT_EQ(r.follow.best_epoch, 0);
  EXPECT_TRUE(r.follow.trained);
  EXPECT_DOUBLE_EQ(r.follow.best_val_mae, r.follow.initial_val_mae);
  EXPECT_NE(r.follow.note.find("kept"), std::string::npos) << r.follow.note;
  nn::ThreadPool pool(1);
  nn::DrivingModel a = nn::load_driving_model(o.out, pool), b = nn::load_driving_model(f.out, pool);
  auto va = a.follow->parameters().values(), vb = b.follow->parameters().values();
  EXPECT_TRUE(std::equal(va.begin(), va.end(), vb.begin()));
  EXPECT_EQ(b.info.follow.status, nn::NetworkStatus::trained);
}

TEST_F(TrainerTest, CancelLeavesTheLastGoodCheckpoint) {
  TrainingSet d = data();
  TrainOptions o = options("m.gdm");
  o.epochs = 50;
  std::atomic<bool> cancel{false};
  int epochs_done = 0;
  TrainResult r = train_driving_model(
      d, o,
      [&](const TrainProgress& p) {
        if (p.epoch_end && ++epochs_done == 2) cancel = true;
      },
      &cancel);
  EXPECT_TRUE(r.interrupted);
  EXPECT_LE(r.follow.epochs_run, 3);
  nn::ThreadPool pool(1);
  nn::DrivingModel m = nn::load_driving_model(o.out, pool);  // a whole, valid file
  EXPECT_TRUE(m.info.training["interrupted"].get<bool>());
}

TEST_F(TrainerTest, NoTrainingFramesIsAClearError) {
  fixture::FixtureOptions o;
  o.frames = 10;
  o.overtake = {{0, 10}};  // everything is overtake: no follow frames
  fixture::write_fixture_drive(tmp / "only" / "T1_01", o);
  Problems p;
  TrainingSetOptions so;
  TrainingSet d = TrainingSet::open(tmp / "only", so, p);
  EXPECT_THROW(train_driving_model(d, options("x.gdm"), nullptr), InputError);
}

}  // namespace
