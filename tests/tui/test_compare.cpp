// Two models side by side in the review TUI: model B's own worker fills FrameResult::b as A's
// fills A's (each checked against its model run directly), :worst and the flag rule rank by
// |A - B|, :compare off ends the comparison, and the segment export names both models.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "app/tui/controller.hpp"
#include "core/infer/predictor.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// One dataset with two models (trained once for the suite): A with real-gaze dropout (seed 1), B
// uniform (seed 2).
struct CompareTest : ::testing::Test {
  static inline std::optional<test::TempDir> data;
  static fs::path ds() { return data->path() / "ds"; }
  static fs::path model_a() { return ds() / "models" / "a.gdm"; }
  static fs::path model_b() { return ds() / "models" / "b.gdm"; }

  static void SetUpTestSuite() {
    data.emplace();
    fixture::FixtureOptions o;
    o.frames = 48;
    fixture::write_fixture_drive(ds() / "T1_01", o);
    test::write_text(ds() / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[]})");
    for (const auto& [out, args] :
         {std::pair{model_a(), " --seed 1"}, std::pair{model_b(), " --variant uniform --seed 2"}}) {
      auto t = test::run(std::string(GAZEDROP_BIN) + " train " + test::shell_quote(ds().string()) +
                         " --epochs 1 --batch 16 --quiet" + args + " --out " + test::shell_quote(out.string()));
      ASSERT_EQ(t.exit_code, 0) << t.err;
    }
    test::write_text(ds() / "dataset.json",
                     R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/a.gdm"})");
  }
  static void TearDownTestSuite() { data.reset(); }

  std::optional<app::ReviewSession> session;
  ui::AppState state;
  std::optional<app::Controller> ctl;

  void SetUp() override {
    std::error_code ec;
    fs::remove_all(ds() / "T1_01" / ".gazedrop", ec);  // every test computes its predictions
    Problems p;
    session.emplace(app::ReviewSession::open({ds()}, p, {false}));
    ctl.emplace(*session, state, ui::Keymap::defaults());
  }
  void TearDown() override {
    ctl.reset();
    session.reset();
  }
  void keys(const std::string& s) {
    for (char c : s) ctl->on_key(c == '\n' ? '\r' : c);
  }
  const std::vector<ui::FrameResult>& results() const { return state.drives[0].results; }
  bool all_known() const {
    return std::all_of(results().begin(), results().end(),
                       [](const ui::FrameResult& r) { return !std::isnan(r.mc_var) && !std::isnan(r.b.mc_var); });
  }
  bool poll_until_all_known() {
    const auto t0 = Clock::now();
    while (std::chrono::duration<double>(Clock::now() - t0).count() < test::budget(120)) {
      ctl->poll_jobs();
      if (all_known()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // What a model predicts for every frame, run directly (one thread, the TUI's MC passes).
  std::vector<FramePrediction> direct(const fs::path& model) {
    PredictionSettings ps;
    ps.threads = 1;
    std::unique_ptr<Predictor> p = load_predictor(model, ps);
    std::vector<long> frames(static_cast<std::size_t>(session->drives()[0].drive.frame_count()));
    for (std::size_t i = 0; i < frames.size(); ++i) frames[i] = static_cast<long>(i);
    Problems problems;
    return p->predict_frames(session->drives()[0].drive, session->drives()[0].labels.segments(), frames, problems);
  }
};

TEST_F(CompareTest, ModelBFillsItsOwnResultsBesideA) {
  ASSERT_TRUE(ctl->load_model(model_a())) << state.message;
  ASSERT_TRUE(ctl->load_compare(model_b())) << state.message;
  EXPECT_EQ(state.compare_model, "b.gdm");
  EXPECT_EQ(state.drives[0].model_name, "a.gdm");
  ASSERT_TRUE(poll_until_all_known()) << state.message;
  // The worker predicts 4 frames per call, the direct run 32: the GEMMs' blocking differs, so the
  // last bits may too.
  const auto a = direct(model_a()), b = direct(model_b());
  auto near = [](float x, float want) { return std::abs(x - want) <= 1e-5f + 1e-4f * std::abs(want); };
  for (std::size_t f = 0; f < results().size(); ++f) {
    const ui::FrameResult& r = results()[f];
    EXPECT_TRUE(near(r.predicted, a[f].deterministic)) << "frame " << f << ": " << r.predicted;
    EXPECT_TRUE(near(r.mc_var, a[f].mc_var)) << "frame " << f << ": " << r.mc_var;
    EXPECT_TRUE(near(r.b.predicted, b[f].deterministic)) << "frame " << f << ": " << r.b.predicted;
    EXPECT_TRUE(near(r.b.mc_var, b[f].mc_var)) << "frame " << f << ": " << r.b.mc_var;
    EXPECT_EQ(r.b.network, b[f].network) << "frame " << f;
  }
  // Two different models: they disagree somewhere.
  EXPECT_TRUE(std::any_of(results().begin(), results().end(), [](const ui::FrameResult& r) { return r.diff() != 0; }));

  keys(":compare off\n");
  EXPECT_EQ(state.compare_model, "");
  EXPECT_TRUE(std::all_of(results().begin(), results().end(),
                          [](const ui::FrameResult& r) { return std::isnan(r.b.predicted); }));
  EXPECT_FALSE(std::isnan(results()[0].predicted)) << "A's results must stay";
}

TEST_F(CompareTest, WorstAndFlagsRankByTheDifference) {
  ASSERT_TRUE(ctl->load_model(model_a())) << state.message;
  keys(":worst 3 diff\n");
  EXPECT_TRUE(state.message_is_error) << "without B there is no difference to rank by";
  ASSERT_TRUE(ctl->load_compare(model_b())) << state.message;
  ASSERT_TRUE(poll_until_all_known()) << state.message;

  // The three largest |A - B|, found here from the results.
  std::vector<long> frames(results().size());
  for (std::size_t i = 0; i < frames.size(); ++i) frames[i] = static_cast<long>(i);
  auto gap = [&](long f) { return std::abs(results()[static_cast<std::size_t>(f)].diff()); };
  std::stable_sort(frames.begin(), frames.end(), [&](long x, long y) { return gap(x) > gap(y); });
  keys(":worst 3 diff\n");
  ASSERT_EQ(state.mode, ui::Mode::list) << state.message;
  EXPECT_EQ(state.list.frames, (std::vector<long>{frames[0], frames[1], frames[2]}));
  EXPECT_NE(state.list.title.find("|A - B|"), std::string::npos) << state.list.title;
  EXPECT_NE(state.list.lines[0].find("A-B "), std::string::npos) << state.list.lines[0];
  keys("\n");
  EXPECT_EQ(state.cursor, frames[0]);

  // diff>T flags exactly the frames above T: half-way between the largest and the second largest.
  const float t = (gap(frames[0]) + gap(frames[1])) / 2;
  keys("g:set flag=diff>" + std::to_string(t) + "\nf");
  EXPECT_EQ(state.cursor, frames[0]);
  EXPECT_NE(state.message.find("flag 1/1 by diff>"), std::string::npos) << state.message;
}

TEST_F(CompareTest, TheWorstListFollowsTheJobAsItFills) {
  ASSERT_TRUE(ctl->load_model(model_a())) << state.message;
  keys(":worst 5\n");
  ASSERT_EQ(state.mode, ui::Mode::list);
  const auto t0 = Clock::now();
  while (state.list.frames.size() < 5 && std::chrono::duration<double>(Clock::now() - t0).count() < test::budget(60)) {
    ctl->poll_jobs();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(state.list.frames.size(), 5u) << "the open list was not refreshed while MC filled in";
}

TEST_F(CompareTest, ABadModelBIsNamedAndNothingIsCompared) {
  keys(":compare models/b.gdm\n");  // no model A yet
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("no current model"), std::string::npos) << state.message;
  ASSERT_TRUE(ctl->load_model(model_a())) << state.message;
  const fs::path bad = data->path() / "bad.gdm";
  test::write_text(bad, "GDM1 not a model");
  keys(":compare " + bad.string() + "\n");
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("model B not loaded"), std::string::npos) << state.message;
  EXPECT_NE(state.message.find("bad.gdm"), std::string::npos) << state.message;
  EXPECT_EQ(state.compare_model, "");
}

TEST_F(CompareTest, TheSegmentExportDrawsBothModels) {
  ASSERT_TRUE(ctl->load_model(model_a())) << state.message;
  ASSERT_TRUE(ctl->load_compare(model_b())) << state.message;
  ASSERT_TRUE(poll_until_all_known()) << state.message;
  keys(":set export_dir=" + (data->path() / "exp").string() + "\n");
  keys("5gi9lo");  // an overtake 5-14 to export
  keys("E");
  const auto t0 = Clock::now();
  while (ctl->running_jobs().size() > 0 &&
         std::chrono::duration<double>(Clock::now() - t0).count() < test::budget(60)) {
    ctl->poll_jobs();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ctl->poll_jobs();
  const auto seg = segment_at(state.drives[0].segments, state.cursor);
  ASSERT_TRUE(seg);
  char span[32];
  std::snprintf(span, sizeof span, "_f%06ld-%06ld", seg->start, seg->end - 1);
  const fs::path timeline = data->path() / "exp" / ("T1_01" + std::string(span) + "_timeline.png");
  EXPECT_NE(state.message.find("wrote "), std::string::npos) << state.message;
  cv::Mat png = cv::imread(timeline.string());
  ASSERT_FALSE(png.empty()) << timeline;
  // B's line and variance are drawn in the export's blue (BGR 178, 114, 0), which one model alone
  // uses only for its variance: in the steering panel (the top 45% of the plots) it is B's.
  int blue = 0;
  for (int y = 100; y < 420; ++y)
    for (int x = 100; x < png.cols - 70; ++x) blue += png.at<cv::Vec3b>(y, x) == cv::Vec3b(178, 114, 0);
  EXPECT_GT(blue, 50);
}

}  // namespace
