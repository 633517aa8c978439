// Provenance where results are shown: a model records its training drives by content and how their
// gaze was paired; `train` says when that gaze is synthetic; `eval` marks it per track and warns when
// an unseen drive is one the model was trained on (even renamed); overlays and timelines name a
// synthetic pairing.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/drive_hash.hpp"
#include "core/export/export_job.hpp"
#include "core/nn/driving_model.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::contains;
using test::gazedrop;
using test::q;

// Marks a drive's gaze as laid over its frames from another recording.
void make_synthetic(const fs::path& drive) {
  auto j = nlohmann::json::parse(test::read_text(drive / "drive.json"));
  j["gaze"]["pairing"] = "synthetic";
  test::write_text(drive / "drive.json", j.dump(2));
}

nlohmann::json training_block(const fs::path& model) {
  nn::ThreadPool pool(1);
  return nn::load_driving_model(model, pool).info.training;
}

TEST(Provenance, TrainRecordsItsDrivesAndEvalFindsATrainedDriveOnAnUnseenTrack) {
  test::TempDir tmp;
  // T3_01 (unseen) has the same content as T1_01 (seen): the same seed.
  fixture::write_fixture_dataset(tmp / "ds", {}, 1);
  make_synthetic(tmp / "ds" / "T1_01");
  auto train = gazedrop("train " + q(tmp / "ds") + " --epochs 1 --batch 16 --out " + q(tmp / "m.gdm") + " --json");
  ASSERT_EQ(train.exit_code, 0) << train.err;
  EXPECT_TRUE(contains(train.err, "1 of 1 training drives have synthetic pairing (gaze from another recording): T1_01"))
      << train.err;
  EXPECT_EQ(nlohmann::json::parse(train.out)["synthetic_gaze_drives"], nlohmann::json::array({"T1_01"}));

  // The header: the seen drive, by its content hash (computed here from the drive), and its pairing.
  Problems p;
  const Drive seen = Drive::open(tmp / "ds" / "T1_01", p);
  const auto training = training_block(tmp / "m.gdm");
  const auto& drives = training["drives"];
  ASSERT_EQ(drives.size(), 1u) << training.dump(2);
  EXPECT_EQ(drives[0]["name"], "T1_01");
  EXPECT_EQ(drives[0]["hash"], drive_content_hash(seen));
  EXPECT_EQ(drives[0]["gaze_pairing"], "synthetic");

  auto eval = gazedrop("eval " + q(tmp / "ds") + " --model " + q(tmp / "m.gdm") + " --json");
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_TRUE(contains(eval.err, "T3_01 is on an unseen track but the model was trained on it (as T1_01)")) << eval.err;
  auto j = nlohmann::json::parse(eval.out);
  EXPECT_EQ(j["unseen_drives_trained_on"], nlohmann::json::array({"T3_01"}));
  EXPECT_EQ(j["tracks"]["T1"]["gaze_pairing"], "synthetic");
  EXPECT_EQ(j["tracks"]["T3"]["gaze_pairing"], "recorded");
  EXPECT_EQ(j["seen"]["gaze_pairing"], "synthetic");
  auto text = gazedrop("eval " + q(tmp / "ds") + " --model " + q(tmp / "m.gdm"));
  EXPECT_TRUE(contains(text.out, "warning: the model was trained on 1 of the unseen drives")) << text.out;
  EXPECT_TRUE(contains(text.out, "zero MAE  gaze")) << text.out;

  // A different unseen drive: no warning.
  test::TempDir other;
  fixture::write_fixture_dataset(other / "ds", {}, 7);
  auto clean = gazedrop("eval " + q(other / "ds") + " --model " + q(tmp / "m.gdm") + " --json");
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_FALSE(contains(clean.err, "trained on it")) << clean.err;
  EXPECT_EQ(nlohmann::json::parse(clean.out)["unseen_drives_trained_on"], nlohmann::json::array());
}

TEST(Provenance, TheContentHashFollowsTheContentNotTheName) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "a");
  fs::copy(tmp / "a", tmp / "renamed", fs::copy_options::recursive);
  fixture::FixtureOptions o;
  o.seed = 2;
  fixture::write_fixture_drive(tmp / "b", o);
  Problems p;
  const std::string a = drive_content_hash(Drive::open(tmp / "a", p));
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(drive_content_hash(Drive::open(tmp / "renamed", p)), a);
  EXPECT_NE(drive_content_hash(Drive::open(tmp / "b", p)), a);
}

TEST(Provenance, OverlaysAndTimelinesNameASyntheticPairing) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  make_synthetic(tmp / "d");
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  DriveExportContext c;
  c.drive = &d;
  c.predictions.resize(static_cast<std::size_t>(d.frame_count()));
  FrameGazeStatsCalculator stats;
  EXPECT_TRUE(overlay_data(c, 3, stats).synthetic_gaze);
  EXPECT_TRUE(timeline_data(c, {0, 9}, stats).synthetic_gaze);
  // The legends differ from a recorded pairing's.
  OverlayData o = overlay_data(c, 3, stats);
  OverlayData recorded = o;
  recorded.synthetic_gaze = false;
  EXPECT_GT(cv::norm(render_overlay(o), render_overlay(recorded), cv::NORM_L1), 0);
  TimelineData t = timeline_data(c, {0, 9}, stats);
  TimelineData t_recorded = t;
  t_recorded.synthetic_gaze = false;
  EXPECT_GT(cv::norm(render_timeline(t), render_timeline(t_recorded), cv::NORM_L1), 0);
}

}  // namespace
