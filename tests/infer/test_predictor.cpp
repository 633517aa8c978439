// The predictor: deterministic and MC results, the network chosen by the overtake label, results
// independent of batching, and the cache keyed by model, labels, T and gaze.
#include <gtest/gtest.h>

#include "core/infer/predictor.hpp"
#include "core/infer/result_cache.hpp"
#include "core/input/batch_builder.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

struct PredictorTest : ::testing::Test {
  test::TempDir tmp;
  fs::path model = tmp / "m.gdm";
  std::optional<Drive> drive;
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 30;
    fixture::write_fixture_drive(tmp / "T1_01", o);
    Problems p;
    drive.emplace(Drive::open(tmp / "T1_01", p));
    // Two different seeded networks, so that the choice of network is visible.
    nn::ThreadPool pool(1);
    nn::PilotNet follow(pool, 11), overtake(pool, 22);
    nn::DrivingModelInfo info;
    info.variant = nn::DropoutVariant::real;
    info.dp = 0.7f;
    info.follow.status = nn::NetworkStatus::trained;
    info.overtake.status = nn::NetworkStatus::trained;
    nn::save_driving_model(model, info, follow, &overtake);
  }
};

TEST_F(PredictorTest, DeterministicMatchesTheNetworkOnAHandMadeBatch) {
  PredictionSettings s;
  s.mc_passes = 0;
  auto pred = load_predictor(model, s);
  Segments segs = {{SegmentKind::overtake, 10, 20}};
  std::vector<long> frames = {3, 12, 25};
  Problems p;
  auto out = pred->predict_frames(*drive, segs, frames, p);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].network, 0);
  EXPECT_EQ(out[1].network, 1);
  EXPECT_EQ(out[2].network, 0);
  // By hand: prepare frame 12 exactly as documented and run the overtake network.
  nn::ThreadPool pool(1);
  nn::DrivingModel m = nn::load_driving_model(model, pool);
  std::vector<DriveInput> in = {{&*drive, segs, TrackSplit::seen}};
  std::vector<FrameRef> refs = {{0, 12, 0.f, NetworkKind::overtake, SampleSplit::test, false}};
  PreparedFrames pf =
      PreparedFrames::build(in, refs, m.info.input, GazeProvider(nn::DropoutVariant::real, m.info.input), p);
  BatchBuilder b(pf, 0.7f, 1);
  std::vector<std::size_t> idx = {0};
  nn::ConstTensor y = m.overtake->predict(b.build(idx));
  EXPECT_FLOAT_EQ(out[1].deterministic, y.data[0]);
  EXPECT_GT(out[1].drop_rate, 0.3f);
  EXPECT_LT(out[1].drop_rate, 0.7f);
}

TEST_F(PredictorTest, McResultsDoNotDependOnBatchingAndRepeat) {
  PredictionSettings s;
  s.mc_passes = 20;
  auto pred = load_predictor(model, s);
  Problems p;
  std::vector<long> all(30);
  for (long i = 0; i < 30; ++i) all[static_cast<std::size_t>(i)] = i;
  auto a = pred->predict_frames(*drive, {}, all, p);
  std::vector<long> one = {17};
  auto b = pred->predict_frames(*drive, {}, one, p);
  if (test::sanitized_build) {
    // The passes' outputs may differ in their last bits there, and a variance of 5e-10 deg^2 over
    // 20 nearly equal outputs magnifies one ulp of an output to ~1e-4 of itself.
    EXPECT_NEAR(a[17].mc_mean, b[0].mc_mean, 1e-6);
    EXPECT_NEAR(a[17].mc_var, b[0].mc_var, 1e-2 * b[0].mc_var);
  } else {
    EXPECT_EQ(a[17].mc_mean, b[0].mc_mean);
    EXPECT_EQ(a[17].mc_var, b[0].mc_var);
  }
  EXPECT_EQ(a[17].mc_passes, 20);
  EXPECT_GT(a[17].mc_var, 0.f);
  // The MC mean sits near the deterministic prediction (the F*K approximation), not on it.
  EXPECT_NE(a[17].mc_mean, a[17].deterministic);
}

TEST_F(PredictorTest, TheFollowNetworkServesWhenThereIsNoOvertakeNetwork) {
  nn::ThreadPool pool(1);
  nn::PilotNet follow(pool, 11);
  nn::DrivingModelInfo info;
  info.follow.status = nn::NetworkStatus::trained;
  info.overtake = {nn::NetworkStatus::not_trained, 5, "too few"};
  nn::save_driving_model(tmp / "f.gdm", info, follow, nullptr);
  PredictionSettings s;
  s.mc_passes = 0;
  auto full = load_predictor(model, s), follow_only = load_predictor(tmp / "f.gdm", s);
  Problems p;
  std::vector<long> f = {12};
  Segments ot = {{SegmentKind::overtake, 10, 20}};
  auto x = follow_only->predict_frames(*drive, ot, f, p);
  auto y = full->predict_frames(*drive, {}, f, p);  // the same follow network, no overtake label
  EXPECT_EQ(x[0].network, 0);
  EXPECT_EQ(x[0].deterministic, y[0].deterministic);
}

TEST_F(PredictorTest, CacheRoundTripsAndEditingALabelInvalidatesIt) {
  std::string id = model_identity(model);
  std::string k1 = prediction_cache_key(id, "labels-a", 50, nn::DropoutVariant::real);
  std::string k2 = prediction_cache_key(id, "labels-b", 50, nn::DropoutVariant::real);
  std::string k3 = prediction_cache_key(id, "labels-a", 10, nn::DropoutVariant::real);
  EXPECT_NE(k1, k2);
  EXPECT_NE(k1, k3);
  std::vector<FramePrediction> r(30);
  r[4] = {1.5f, 1, 1.4f, 0.25f, 50, 0.6f, true};
  ASSERT_TRUE(save_prediction_cache(drive->path(), k1, r));
  auto back = load_prediction_cache(drive->path(), k1, 30);
  EXPECT_FLOAT_EQ(back[4].deterministic, 1.5f);
  EXPECT_EQ(back[4].network, 1);
  EXPECT_FLOAT_EQ(back[4].mc_var, 0.25f);
  EXPECT_TRUE(back[4].gaze_fallback);
  EXPECT_FALSE(back[3].known());
  // Another label hash: nothing is reused.
  auto other = load_prediction_cache(drive->path(), k2, 30);
  EXPECT_FALSE(other[4].known());
  // A changed model file: another identity.
  std::string bytes = test::read_text(model);
  bytes[bytes.size() / 2] ^= 1;
  test::write_text(tmp / "m2.gdm", bytes);
  EXPECT_NE(model_identity(tmp / "m2.gdm"), id);
  // Two valid models of the same size (every driving model file has the same size) differ too: the
  // identity is not a CRC32 of the whole file, which is the same for every file ending in its own CRC.
  {
    nn::ThreadPool pool(1);
    nn::PilotNet other(pool, 999);
    nn::save_driving_model(tmp / "m3.gdm", nn::DrivingModelInfo{}, other, nullptr);
    nn::PilotNet another(pool, 1000);
    nn::save_driving_model(tmp / "m4.gdm", nn::DrivingModelInfo{}, another, nullptr);
    ASSERT_EQ(fs::file_size(tmp / "m3.gdm"), fs::file_size(tmp / "m4.gdm"));
    EXPECT_NE(model_identity(tmp / "m3.gdm"), model_identity(tmp / "m4.gdm"));
  }
  // A corrupt cache file is ignored.
  fs::path f = drive->path() / ".gazedrop" / ("predictions-" + k1 + ".bin");
  std::string c = test::read_text(f);
  c[40] ^= 0x55;
  test::write_text(f, c);
  EXPECT_FALSE(load_prediction_cache(drive->path(), k1, 30)[4].known());
}

}  // namespace
