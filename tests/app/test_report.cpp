// `gazedrop report`: a tiny plan runs every experiment end to end, writes the markdown and charts
// from its results, resumes after a stop without redoing what was done, and judges claims by the
// signs of the paired differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/report/report_runner.hpp"
#include "app/report/report_writer.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
using namespace gd::app;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

ReportPlan tiny_plan() {
  ReportPlan p;
  p.name = "tiny";
  p.sim.trials = 1;
  p.sim.seconds = 10;
  p.seeds = {1};
  p.dp_sweep = {0.1, 0.7};
  p.epochs = 1;
  p.mc_passes = 4;
  p.mc_stride = 7;
  p.gaze_epochs = 1;
  p.closed_loop_km = 0.15;
  p.closed_loop_traffic = {"none"};
  return p;
}

std::string text(const fs::path& p) { return test::read_text(p); }

}  // namespace

TEST(Report, TinyPlanRunsEveryExperimentWritesTheReportAndResumes) {
  test::TempDir dir;
  ReportInputs in;
  in.out = dir / "rep";
  in.plan = tiny_plan();
  in.command_line = "test";
  std::vector<std::string> lines;
  std::atomic<bool> cancel{false};
  // Stop after the first trained model: the results hold it, and the report says it is unfinished.
  json first = run_report(
      in,
      [&](const std::string& l) {
        lines.push_back(l);
        if (l.rfind("[1/", 0) == 0) cancel = true;
      },
      &cancel);
  EXPECT_TRUE(first.value("interrupted", false));
  ASSERT_EQ(first["runs"].size(), 1u);
  const std::string first_id = first["runs"].begin().key();
  const auto first_model = fs::last_write_time(first["runs"][first_id]["model"].get<std::string>());

  cancel = false;
  lines.clear();
  json r = run_report(
      in, [&](const std::string& l) { lines.push_back(l); }, &cancel);
  EXPECT_TRUE(r.value("finished", false));
  EXPECT_FALSE(r.contains("interrupted"));
  ASSERT_FALSE(lines.empty());
  EXPECT_NE(lines.front().find("resuming"), std::string::npos) << lines.front();
  // The model of the first run was not trained again.
  EXPECT_EQ(fs::last_write_time(r["runs"][first_id]["model"].get<std::string>()), first_model);

  // Every planned model was trained and measured on both splits.
  for (const RunSpec& s : in.plan.runs()) {
    ASSERT_TRUE(r["runs"].contains(s.id())) << s.id();
    const json& e = r["runs"][s.id()]["eval"];
    for (const char* split : {"seen", "unseen"}) {
      EXPECT_GT(e[split]["frames"].get<long>(), 0) << s.id() << " " << split;
      EXPECT_TRUE(std::isfinite(e[split]["mae"].get<double>())) << s.id();
      EXPECT_GT(e[split]["mc_frames"].get<long>(), 0) << s.id();
      EXPECT_GE(e[split]["mc_var"].get<double>(), 0) << s.id();
      EXPECT_GT(e[split]["zero_mae"].get<double>(), 0) << s.id();
    }
    // The measured drop rate follows the variant: uniform's is its dp.
    if (s.variant == nn::DropoutVariant::uniform) {
      EXPECT_NEAR(e["unseen"]["drop_rate"].get<double>(), s.dp, 1e-4) << s.id();
    }
    EXPECT_EQ(e["unseen"]["mc_frames"].get<long>(),
              (e["unseen"]["frames"].get<long>() + e["seen"]["frames"].get<long>() + in.plan.mc_stride - 1) /
                      in.plan.mc_stride -
                  e["seen"]["mc_frames"].get<long>());
  }
  // Table 1 on every track, the real-trained model with estimated gaze, the closed loop of every policy.
  EXPECT_EQ(r["table1"]["tracks"].size(), 5u);
  EXPECT_GT(r["table1"]["unseen"]["frames"].get<long>(), 0);
  EXPECT_TRUE(r["cross"].contains("real_dp0.7_s1@estimated"));
  for (const char* p : {"expert", "zero", "uniform", "real", "estimated"}) {
    const std::string id = std::string(p) + "|none|s1";
    ASSERT_TRUE(r["closed_loop"].contains(id)) << id;
    EXPECT_EQ(r["closed_loop"][id]["tracks"].size(), 3u) << id;  // the unseen tracks
  }
  EXPECT_EQ(r["closed_loop"]["expert|none|s1"]["summary"]["infractions"], 0);

  const fs::path md = write_report(in.out, r, in.plan, {"test build", "today"});
  const std::string m = text(md);
  for (const char* part : {"## The paper's claims, one by one", "## 1. The drop probability sweep", "## 4. Gaze maps",
                           "## 5. Closed loop", "real gaze dropout lowers the unseen MAE", "-28.3%", "test build"})
    EXPECT_NE(m.find(part), std::string::npos) << part;
  EXPECT_EQ(m.find("unfinished"), std::string::npos);
  for (const char* png :
       {"dp_sweep.png", "methods_mae.png", "mc_variance.png", "variance_vs_drop.png", "closed_loop.png"}) {
    cv::Mat img = cv::imread((in.out / png).string());
    EXPECT_FALSE(img.empty()) << png;
  }
}

// DAgger: each method's model drives the seen tracks, and the model is trained again on the dataset
// plus the recorded drives, which only train (the validation frames stay the dataset's).
TEST(Report, DaggerRoundsRecordOnTheSeenTracksAndTrainAgain) {
  test::TempDir dir;
  ReportInputs in;
  in.out = dir / "rep";
  in.plan = tiny_plan();
  in.plan.dp_sweep = {};
  in.plan.blob = in.plan.matched_uniform = false;
  in.plan.dagger = {1, 0.2, 1, "light"};
  in.command_line = "test";
  json r = run_report(in, [](const std::string&) {});
  ASSERT_TRUE(r.value("finished", false));
  ASSERT_EQ(r["runs"].size(), 3u);  // uniform, real, estimated
  for (const RunSpec& s : in.plan.runs()) {
    const json& run = r["runs"][s.id()];
    ASSERT_TRUE(run.contains("dagger")) << s.id();
    ASSERT_EQ(run["dagger"].size(), 1u);
    const json& round = run["dagger"][0];
    EXPECT_EQ(round["recorded_drives"].get<int>(), 2) << s.id();  // one episode on each seen track
    // The dataset's training frames (1 trial of 10 s per seen track: the last 15% validate) and the recorded ones.
    EXPECT_GT(round["train_frames"].get<long>(), 2 * 85) << s.id();
    EXPECT_TRUE(fs::exists(in.out / "models" / (s.id() + "_r0.gdm")));
    for (const char* track : {"T1_e01", "T2_e01"}) {
      const fs::path drive = in.out / "dagger" / s.id() / "round1" / track;
      EXPECT_TRUE(fs::exists(drive / "frames.csv")) << drive;
      EXPECT_TRUE(fs::exists(drive / "gaze.csv")) << drive;
    }
  }
}

TEST(Report, OtherSettingsInTheSameFolderAreRefusedWithoutForce) {
  test::TempDir dir;
  ReportInputs in;
  in.out = dir / "rep";
  in.plan = tiny_plan();
  fs::create_directories(in.out);
  test::write_text(in.out / "results.json", R"({"version": 1, "settings": {"plan": "another"}})");
  try {
    run_report(in, [](const std::string&) {});
    FAIL() << "expected a refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("results.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--force"), std::string::npos) << e.what();
  }
}

// A report never writes over a user's files: a non-empty folder that is not a report, a dataset, or
// a folder inside the dataset given are refused before anything is written.
TEST(Report, OutMustBeEmptyOrAReportAndNeverADataset) {
  test::TempDir dir;
  fixture::write_fixture_drive(dir / "ds" / "T1_01");
  test::write_text(dir / "ds" / "dataset.json", R"({"format": "gazedrop-dataset/1", "seen": ["T1"], "unseen": []})");
  fs::create_directories(dir / "mine");
  test::write_text(dir / "mine" / "notes.txt", "mine");
  struct Case {
    fs::path out;
    bool with_dataset;
    const char* says;
  };
  for (const Case& c :
       {Case{dir / "mine", false, "found one with other files"}, Case{dir / "ds", false, "found a dataset"},
        Case{dir / "ds", true, "a report never writes into a dataset"},
        Case{dir / "ds" / "report", true, "a report never writes into a dataset"}}) {
    ReportInputs in;
    in.out = c.out;
    in.plan = tiny_plan();
    if (c.with_dataset) in.dataset = dir / "ds";
    try {
      run_report(in, [](const std::string&) {});
      ADD_FAILURE() << c.out << ": expected a refusal";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(test::read_text(dir / "mine" / "notes.txt"), "mine");
  EXPECT_FALSE(fs::exists(dir / "mine" / "results.json"));
  EXPECT_FALSE(fs::exists(dir / "ds" / "results.json"));
  EXPECT_FALSE(fs::exists(dir / "ds" / "report"));
  EXPECT_FALSE(fs::exists(dir / "ds" / "models"));
}

TEST(Report, VerdictFollowsThePairedSigns) {
  EXPECT_EQ(verdict({-3, -1, -20}, true), "holds on every seed");
  EXPECT_EQ(verdict({-30, 2, -1}, true), "holds on average, not on every seed");
  EXPECT_EQ(verdict({5, -1}, true), "does not hold");
  EXPECT_EQ(verdict({}, true), "not measured");
  EXPECT_EQ(verdict({4, 1}, false), "holds on every seed");
  EXPECT_EQ(verdict({0, 1}, false), "holds on average, not on every seed");
}

TEST(Report, CommandLineRefusesContradictions) {
  test::TempDir dir;
  const std::string out = test::shell_quote((dir / "r").string());
  for (const char* plans : {"--quick --full", "--standard --quick", "--full --standard"}) {
    auto both = test::run(std::string(GAZEDROP_BIN) + " report " + plans + " --out " + out);
    EXPECT_EQ(both.exit_code, 1) << plans;
    EXPECT_NE(both.err.find("--quick/--standard/--full: expected one of them"), std::string::npos) << both.err;
  }
  auto data = test::run(std::string(GAZEDROP_BIN) + " report --sim --dataset " + out + " --out " + out);
  EXPECT_EQ(data.exit_code, 1);
  EXPECT_NE(data.err.find("--dataset/--sim"), std::string::npos) << data.err;
  auto missing = test::run(std::string(GAZEDROP_BIN) + " report --dataset /nonexistent/ds --out " + out);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/ds"), std::string::npos) << missing.err;
}

TEST(Report, AUsersDatasetWithoutGazeRunsWhatItAllowsAndSaysWhatItSkipped) {
  test::TempDir dir;
  fixture::FixtureOptions o;
  o.frames = 60;
  o.gaze = false;
  fixture::write_fixture_dataset(dir / "ds", o, 2);
  auto listing = [&] {
    std::vector<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(dir / "ds")) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
  };
  const auto before = listing();
  ReportInputs in;
  in.out = dir / "rep";
  in.dataset = dir / "ds";
  in.plan = tiny_plan();
  in.plan.dp_sweep = {0.1};
  json r = run_report(in, [](const std::string&) {});
  EXPECT_TRUE(r.value("finished", false));
  EXPECT_TRUE(r["gaze_network"].contains("skipped"));
  EXPECT_TRUE(r["table1"].contains("skipped"));
  EXPECT_TRUE(r["runs"]["real_dp0.7_s1"].contains("skipped"));
  EXPECT_TRUE(r["runs"]["estimated_dp0.7_s1"].contains("skipped"));
  // Uniform dropout and the blob need no gaze; the closed loop needs the simulator.
  EXPECT_TRUE(r["runs"]["uniform_dp0.1_s1"].contains("eval"));
  EXPECT_TRUE(r["runs"]["blob_dp0.7_s1"].contains("eval"));
  EXPECT_TRUE(r.contains("closed_loop_skipped"));
  // Nothing was written into the user's dataset.
  EXPECT_EQ(listing(), before);
  const std::string m = text(write_report(in.out, r, in.plan, {"b", "d"}));
  EXPECT_NE(m.find("Not trained (no frame has recorded gaze)"), std::string::npos) << m;
  EXPECT_NE(m.find("Skipped: the dataset is not the simulator's"), std::string::npos);
}
