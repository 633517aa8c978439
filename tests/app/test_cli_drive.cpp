// `gazedrop drive` as a script runs it: the reference policies, a model in closed loop, and a
// recorded episode that opens as a drive and predicts as the closed loop did.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "core/drive/drive.hpp"
#include "core/infer/predictor.hpp"
#include "core/labels/label_store.hpp"
#include "core/util/csv.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;
using test::q;

}  // namespace

TEST(CliDrive, ExpertReferenceAsJson) {
  auto r = gazedrop("drive --policy expert --track T4 --km 0.4 --episodes 2 --seed 3 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["track"], "T4");
  EXPECT_EQ(j["policy"], "expert");
  ASSERT_EQ(j["episodes"].size(), 2u);
  EXPECT_GE(j["episodes"][0]["distance_m"].get<double>(), 400);
  EXPECT_EQ(j["summary"]["infractions"], 0);
  EXPECT_EQ(j["summary"]["between_is_lower_bound"], true);
  // The same seed gives the same starts; another seed others.
  auto again =
      nlohmann::json::parse(gazedrop("drive --policy expert --track T4 --km 0.4 --episodes 2 --seed 3 --json").out);
  EXPECT_EQ(again["episodes"][1]["start_s_m"], j["episodes"][1]["start_s_m"]);
  auto other = nlohmann::json::parse(gazedrop("drive --policy expert --track T4 --km 0.4 --seed 4 --json").out);
  EXPECT_NE(other["episodes"][0]["start_s_m"], j["episodes"][0]["start_s_m"]);
}

TEST(CliDrive, ZeroLeavesItsLaneOnACurvyTrack) {
  auto r = gazedrop("drive --policy zero --track T5 --km 0.5 --traffic none");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Table 2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("mean distance between infractions"), std::string::npos);
  EXPECT_EQ(r.out.find("infractions per km                      0.000"), std::string::npos) << r.out;
}

TEST(CliDrive, UsageErrors) {
  auto both = gazedrop("drive --policy expert --model x.gdm");
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find("exactly one of --model"), std::string::npos) << both.err;
  auto neither = gazedrop("drive --track T1");
  EXPECT_EQ(neither.exit_code, 1);
  auto policy = gazedrop("drive --policy banana");
  EXPECT_NE(policy.err.find("expected expert or zero"), std::string::npos) << policy.err;
  auto track = gazedrop("drive --policy zero --track T7");
  EXPECT_EQ(track.exit_code, 1);
  EXPECT_NE(track.err.find("--track"), std::string::npos) << track.err;
  auto model = gazedrop("drive --model /nonexistent/m.gdm");
  EXPECT_EQ(model.exit_code, 1);
  EXPECT_NE(model.err.find("/nonexistent/m.gdm"), std::string::npos) << model.err;
  // No episode is no table of zeros; a seed of -1 is no 18446744073709551615.
  for (const char* bad : {"--episodes 0", "--episodes -1", "--seed -1", "--km nan"}) {
    auto r = gazedrop(std::string("drive --policy zero ") + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.out << r.err;
  }
  // A bad setting is refused before --record makes its folder, so the next good run is not refused.
  test::TempDir tmp;
  for (const char* bad : {"--fps 7", "--track T7"}) {
    auto r = gazedrop(std::string("drive --policy expert --km 0.1 ") + bad + " --record " + q(tmp / "rec"));
    EXPECT_EQ(r.exit_code, 1) << bad;
    EXPECT_FALSE(fs::exists(tmp / "rec")) << bad;
  }
}

TEST(CliDrive, ARecordedEpisodeOpensAndPredictsAsTheClosedLoopDid) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.frames = 60;
  o.overtake = {};
  fixture::write_fixture_dataset(tmp / "ds", o);
  auto t = gazedrop("train " + q(tmp / "ds") + " --variant real --epochs 1 --batch 16 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto r =
      gazedrop("drive --model " + q(tmp / "m.gdm") + " --track T2 --km 0.15 --record " + q(tmp / "rec") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path dir = tmp / "rec" / "T2_e01";
  auto info = gazedrop("info " + q(dir));
  ASSERT_EQ(info.exit_code, 0) << info.err << info.out;
  EXPECT_NE(info.out.find("problems   none"), std::string::npos) << info.out;

  Problems problems;
  Drive drive = Drive::open(dir, problems);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(drive.frame_count(), j["episodes"][0]["frames"].get<long>());
  EXPECT_EQ(drive.meta().extra["closed_loop"]["episode"], 1);
  // The model's prediction of each recorded frame equals what it steered in closed loop: the
  // rendered frame went through the same preparation (and its real gaze from the same samples),
  // whatever the batch it is predicted in.
  CsvFile table = CsvFile::read(dir / "closed_loop.csv");
  ASSERT_EQ(static_cast<long>(table.rows().size()), drive.frame_count() + 1);
  auto predictor = load_predictor(
      tmp / "m.gdm", {.mc_passes = 0, .seed = 20190403, .test_gaze = std::nullopt, .threads = 1, .batch = 32});
  LabelStore labels = LabelStore::open_read_only(drive, problems);
  std::vector<long> frames(static_cast<std::size_t>(drive.frame_count()));
  for (long i = 0; i < drive.frame_count(); ++i) frames[static_cast<std::size_t>(i)] = i;
  const auto got = predictor->predict_frames(drive, labels.segments(), frames, problems);
  for (long i = 0; i < drive.frame_count(); ++i) {
    const auto& row = table.rows()[static_cast<std::size_t>(i + 1)].fields;
    ASSERT_EQ(row.size(), 7u);
    EXPECT_FLOAT_EQ(got[static_cast<std::size_t>(i)].deterministic, static_cast<float>(*parse_double(row[3])))
        << "frame " << i;
    EXPECT_EQ(static_cast<float>(*parse_double(row[2])), static_cast<float>(*parse_double(row[3])))
        << "the deterministic prediction steered";
  }
}

TEST(CliDrive, ProgressLinesWhenStderrIsNotATerminalUnlessQuiet) {
  // A line every 0.05 s here instead of every 5 s.
  auto r = gazedrop("drive --policy expert --track T4 --km 30 --traffic none", "GAZEDROP_PROGRESS_SECONDS=0.05 ");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("driving: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("elapsed"), std::string::npos) << r.err;
  auto q =
      gazedrop("drive --policy expert --track T4 --km 30 --traffic none --quiet", "GAZEDROP_PROGRESS_SECONDS=0.05 ");
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(q.err, "");
}
