// `gazedrop train` and `gazedrop eval` as a script runs them.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;
using test::q;

struct CliTrainTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  void SetUp() override {
    fixture::FixtureOptions o;
    o.frames = 50;
    o.overtake = {{20, 30}};
    fixture::write_fixture_dataset(ds, o);
  }
};

// A value that is no value is refused, not taken for the default (NaN was the 'not given' mark); a
// run whose loss diverges is a failure with no model, not exit 0 without one.
TEST_F(CliTrainTest, BadNumbersAndDivergenceAreFailures) {
  for (const char* bad : {"--dp nan", "--lr nan", "--lr inf", "--seed -1"}) {
    auto r = gazedrop("train " + q(ds) + " --epochs 1 --out " + q(tmp / "bad.gdm") + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
  }
  auto huge = gazedrop("train " + q(ds) + " --epochs 1 --lr 1e308 --out " + q(tmp / "bad.gdm"));
  EXPECT_EQ(huge.exit_code, 1) << huge.err;
  EXPECT_NE(huge.err.find("--lr: expected a learning rate a float can hold"), std::string::npos) << huge.err;
  auto wild = gazedrop("train " + q(ds) + " --epochs 2 --batch 16 --lr 1e6 --out " + q(tmp / "bad.gdm"));
  EXPECT_EQ(wild.exit_code, 1) << wild.err;
  EXPECT_NE(wild.err.find("training diverged"), std::string::npos) << wild.err;
  EXPECT_NE(wild.err.find("no model was written"), std::string::npos) << wild.err;
  EXPECT_FALSE(fs::exists(tmp / "bad.gdm"));
}

TEST_F(CliTrainTest, TrainThenEvalWithJsonKeys) {
  auto t = gazedrop("train " + q(ds) + " --variant real --epochs 2 --batch 16 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("wrote"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("overtake: not trained"), std::string::npos) << t.out;  // 10 frames < 200
  EXPECT_NE(t.err.find("follow   epoch  2/2"), std::string::npos) << t.err;
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "m.gdm") + " --mc 5 --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  auto j = nlohmann::json::parse(e.out);
  for (const char* k : {"model", "variant", "dp", "mc_T", "tracks", "seen", "unseen"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["variant"], "real");
  EXPECT_EQ(j["mc_T"], 5);
  ASSERT_TRUE(j["tracks"].contains("T1"));
  for (const char* k : {"split", "frames", "mae_deg", "mc_mae_deg", "mc_var_deg2", "drop_rate", "no_gaze_frames"})
    EXPECT_TRUE(j["tracks"]["T1"].contains(k)) << k;
  EXPECT_EQ(j["tracks"]["T1"]["split"], "seen");
  EXPECT_EQ(j["tracks"]["T3"]["split"], "unseen");
  EXPECT_EQ(j["tracks"]["T1"]["frames"], 8);   // the last 15% of the single seen drive
  EXPECT_EQ(j["tracks"]["T3"]["frames"], 50);  // every frame of the unseen drive
  for (const char* k : {"frames", "mae_deg", "mc_mae_deg", "mc_var_deg2", "drop_rate", "no_gaze_frames"})
    EXPECT_TRUE(j["seen"].contains(k)) << k;
  EXPECT_GT(j["unseen"]["mc_var_deg2"].get<double>(), 0.0);
  // The zero baseline is the mean |steering| of the frames evaluated: the fixture steers 10 sin(0.2 i).
  double zero = 0;
  for (int i = 0; i < 50; ++i) zero += std::abs(10.0 * std::sin(i * 0.2)) / 50.0;
  EXPECT_NEAR(j["tracks"]["T3"]["zero_mae_deg"].get<double>(), zero, 1e-4);
  auto text = gazedrop("eval " + q(ds) + " --model " + q(tmp / "m.gdm"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("zero MAE"), std::string::npos) << text.out;
}

// Ctrl-C during training (SIGINT to the process, as a terminal sends it): it stops at once, exits 1,
// and the file on disk is the best epoch so far, whole and loadable, with no temporary left beside it.
TEST_F(CliTrainTest, SigintLeavesTheBestEpochSoFar) {
  const fs::path out = tmp / "m.gdm";
  auto r = test::run("sh -c " + test::shell_quote(std::string(GAZEDROP_BIN) + " train " + q(ds) +
                                                  " --epochs 1000 --batch 16 --out " + q(out) +
                                                  " & pid=$!; "
                                                  "while [ ! -f " +
                                                  q(out) +
                                                  " ]; do sleep 0.05; done; "
                                                  "kill -INT $pid; wait $pid; echo rc=$?"));
  EXPECT_NE(r.out.find("rc=1"), std::string::npos) << r.out << r.err;
  EXPECT_NE(r.err.find("interrupted; " + out.string() + " holds the best epoch so far"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("epoch 1000/1000"), std::string::npos) << r.err;  // it did stop
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tmp.path())) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"ds", "m.gdm"}));
  auto e = gazedrop("eval " + q(ds) + " --model " + q(out) + " --json");
  EXPECT_EQ(e.exit_code, 0) << e.err;
}

TEST_F(CliTrainTest, RefusesToOverwriteAndBadModelsExitOne) {
  ASSERT_EQ(gazedrop("train " + q(ds) + " --epochs 1 --out " + q(tmp / "m.gdm")).exit_code, 0);
  auto again = gazedrop("train " + q(ds) + " --epochs 1 --out " + q(tmp / "m.gdm"));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.err.find("exists already (use --force"), std::string::npos) << again.err;
  std::string bytes = test::read_text(tmp / "m.gdm");
  test::write_text(tmp / "cut.gdm", bytes.substr(0, bytes.size() / 2));
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "cut.gdm"));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("cut.gdm"), std::string::npos) << e.err;
  EXPECT_EQ(gazedrop("train " + q(ds) + " --epochs 0 --out " + q(tmp / "z.gdm")).exit_code, 2);
  EXPECT_EQ(gazedrop("train " + q(ds) + " --variant fancy --out " + q(tmp / "z.gdm")).exit_code, 1);
  auto h = gazedrop("train --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("0.1 for uniform"), std::string::npos) << h.out;
}

TEST_F(CliTrainTest, InitKeepsTheVariantAndEvalWritesNothing) {
  ASSERT_EQ(gazedrop("train " + q(ds) + " --variant blob --epochs 1 --out " + q(tmp / "a.gdm")).exit_code, 0);
  auto f =
      gazedrop("train " + q(ds) + " --init " + q(tmp / "a.gdm") + " --epochs 1 --out " + q(tmp / "b.gdm") + " --json");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  EXPECT_EQ(nlohmann::json::parse(f.out)["variant"], "blob");
  std::vector<std::string> before;
  for (auto& e : fs::recursive_directory_iterator(ds)) before.push_back(e.path().string());
  auto e = gazedrop("eval " + q(ds) + " --model " + q(tmp / "b.gdm") + " --test-gaze uniform");
  EXPECT_EQ(e.exit_code, 0) << e.err;
  EXPECT_NE(e.out.find("test gaze uniform"), std::string::npos) << e.out;
  std::vector<std::string> after;
  for (auto& x : fs::recursive_directory_iterator(ds)) after.push_back(x.path().string());
  EXPECT_EQ(before, after);
}

TEST_F(CliTrainTest, WarnsWhenTheNetworkEndsNearTheZeroBaseline) {
  // A learning rate too small to move the weights: the network stays near its initial, almost
  // constant output, whose error is about that of always steering 0.
  auto t = gazedrop("train " + q(ds) + " --variant uniform --epochs 1 --batch 16 --lr 1e-9 --out " + q(tmp / "m.gdm"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.err.find("warning: the follow network's validation MAE"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("of always steering 0"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("samples/s"), std::string::npos) << t.err;
  // A network that learnt something says nothing of the kind.
  auto good =
      gazedrop("train " + q(ds) + " --variant uniform --epochs 8 --batch 8 --lr 1e-3 --out " + q(tmp / "g.gdm"));
  ASSERT_EQ(good.exit_code, 0) << good.err;
  EXPECT_EQ(good.err.find("always steering 0"), std::string::npos) << good.err;
}

// A --gaze-model the user names must load, whether the variant uses it or not.
TEST(CliGazeModelOption, TrainAndEvalRefuseAGazeModelThatDoesNotLoad) {
  test::TempDir tmp;
  const fs::path sample = fs::path(GAZEDROP_SOURCE_DIR) / "sample_data";
  test::write_text(tmp / "bad.gdm", test::read_text(sample / "models" / "gaze.gdm").substr(0, 5000));
  const std::string want = (tmp / "bad.gdm").string() + ": --gaze-model: cannot be used as a gaze model: ";
  auto t =
      gazedrop("train " + q(sample) + " --epochs 1 --gaze-model " + q(tmp / "bad.gdm") + " --out " + q(tmp / "m.gdm"));
  EXPECT_EQ(t.exit_code, 1) << t.err;
  EXPECT_NE(t.err.find(want), std::string::npos) << t.err;
  EXPECT_FALSE(fs::exists(tmp / "m.gdm"));
  auto e = gazedrop("eval " + q(sample) + " --model " + q(sample / "models" / "real.gdm") + " --gaze-model " +
                    q(tmp / "bad.gdm"));
  EXPECT_EQ(e.exit_code, 1) << e.err;
  EXPECT_NE(e.err.find(want), std::string::npos) << e.err;
}

}  // namespace
