// :retrain when things go wrong: a training process that fails on a bad frame, one killed by a
// signal, an evaluation that fails (a full disk), and :cancel. Each time the screen says what
// happened, and the dataset's model, dataset.json and the saved labels stay as they were.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/tui/controller.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::q;

struct RetrainFailureTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  std::string dataset_json;

  void SetUp() override {
    fixture::write_fixture_drive(ds / "T1_01");
    test::write_text(ds / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[]})");
    auto t = test::run(std::string(GAZEDROP_BIN) + " train " + q(ds) + " --epochs 1 --batch 16 --out " +
                       q(ds / "models" / "m.gdm"));
    ASSERT_EQ(t.exit_code, 0) << t.err;
    dataset_json = R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm"})";
    test::write_text(ds / "dataset.json", dataset_json);
  }

  // A stand-in for the gazedrop executable that :retrain runs.
  fs::path script(const std::string& name, const std::string& body) {
    fs::path p = tmp / name;
    test::write_text(p, "#!/bin/sh\n" + body + "\n");
    ::chmod(p.c_str(), 0755);
    return p;
  }

  // Opens the dataset, makes one edit, runs `command` (":retrain ...") with `exe`, and waits until the
  // job is over (`during` runs once while it trains). Returns the status line.
  std::string retrain_with(const fs::path& exe, const std::string& command,
                           const std::function<void(app::Controller&)>& during = {}) {
    Problems p;
    app::ReviewSession session = app::ReviewSession::open({ds}, p, {false});
    ui::AppState state;
    app::Controller ctl(session, state, ui::Keymap::defaults());
    EXPECT_TRUE(ctl.load_model(session.model_path())) << state.message;
    ctl.set_executable(exe);
    for (char c : std::string("30li5lo" + command + "\r")) ctl.on_key(c);
    EXPECT_NE(ctl.retrain_job(), nullptr) << state.message;
    if (during) {
      for (int i = 0; i < 1500 && ctl.retrain_job() && ctl.retrain_job()->epochs().empty(); ++i) {
        ctl.poll_jobs();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      during(ctl);
    }
    for (int i = 0; i < 1500 && ctl.retrain_job(); ++i) {
      ctl.poll_jobs();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(ctl.retrain_job(), nullptr) << "the retraining did not finish";
    return state.message;
  }

  void expect_unchanged() {
    EXPECT_EQ(test::read_text(ds / "dataset.json"), dataset_json);
    auto labels = nlohmann::json::parse(test::read_text(ds / "T1_01" / "labels.json"));
    bool edit_saved = false;
    for (const auto& seg : labels["segments"]) edit_saved |= seg["start"] == 30 && seg["end"] == 36;
    EXPECT_TRUE(edit_saved) << "the edit was saved before the retraining: " << labels.dump();
  }
};

TEST_F(RetrainFailureTest, TrainingThatFailsSaysWhyFromItsLog) {
  auto exe = script("fails", "echo 'T1_01/frames/000003.png: cannot decode the image' >&2; exit 1");
  std::string m = retrain_with(exe, ":retrain epochs=1");
  EXPECT_NE(
      m.find("retraining failed: training failed (exit status 1): T1_01/frames/000003.png: cannot decode the image"),
      std::string::npos)
      << m;
  EXPECT_NE(m.find("unchanged"), std::string::npos) << m;
  expect_unchanged();
}

TEST_F(RetrainFailureTest, KilledTrainingIsReported) {
  std::string m = retrain_with(script("killed", "kill -9 $$"), ":retrain epochs=1");
  EXPECT_NE(m.find("training failed (killed by signal 9)"), std::string::npos) << m;
  expect_unchanged();
  EXPECT_FALSE(fs::exists(ds / "models" / "retrained-1.gdm"));
}

TEST_F(RetrainFailureTest, FailedEvaluationKeepsTheCurrentModel) {
  // Trains for real, then the evaluation (`gazedrop eval`) fails as on a full disk.
  auto exe = script("eval-fails", "if [ \"$1\" = train ]; then exec " + std::string(GAZEDROP_BIN) +
                                      " \"$@\"; fi\necho 'write failed: No space left on device' >&2; exit 1");
  std::string m = retrain_with(exe, ":retrain epochs=1");
  EXPECT_NE(m.find("evaluation failed (exit status 1): write failed: No space left on device"), std::string::npos) << m;
  expect_unchanged();
  EXPECT_TRUE(fs::exists(ds / "models" / "retrained-1.gdm")) << "the trained model is whole: it stays, not current";
}

TEST_F(RetrainFailureTest, CancelStopsTrainingAndLeavesNoModel) {
  std::string m = retrain_with(GAZEDROP_BIN, ":retrain epochs=1000", [](app::Controller& ctl) {
    for (char c : std::string(":cancel\r")) ctl.on_key(c);
  });
  EXPECT_NE(m.find("cancelled; the current model is unchanged"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(ds / "models" / "retrained-1.gdm"));
  expect_unchanged();
}

}  // namespace
