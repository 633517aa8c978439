// The real binary in a real terminal: tmux runs `gazedrop review` on a copy of the sample data
// (TERM=tmux-256color, UTF-8); the test types like a user (send-keys) and reads the screen
// (capture-pane), then checks labels.json and the exported PNG.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "core/drive/drive_lock.hpp"
#include "core/util/problem.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

class Tmux {
 public:
  // A socket of its own per instance: a test that quits and reopens gazedrop starts a second server
  // while the first one's kill-server may still be shutting it down on the same socket.
  explicit Tmux(const fs::path& cwd)
      : socket_("gdtest-" + std::to_string(::getpid()) + "-" + std::to_string(next_id_++)), cwd_(cwd) {}
  ~Tmux() { test::run(base() + " kill-server"); }
  std::string base() const { return "tmux -L " + socket_; }
  bool start(const std::string& command, int width = 160, int height = 50) {
    return test::run(base() + " new-session -d -s e2e -x " + std::to_string(width) + " -y " + std::to_string(height) +
                     " -c " + test::shell_quote(cwd_.string()) + " " +
                     test::shell_quote("env TERM=tmux-256color LANG=C.UTF-8 LC_ALL=C.UTF-8 " + command + "; sleep 30"))
               .exit_code == 0;
  }
  void keys(const std::string& k) { test::run(base() + " send-keys -t e2e " + k); }
  std::string screen() { return test::run(base() + " capture-pane -p -t e2e").out; }
  // Polls the screen until it shows `text` (or the timeout passes); returns the last screen.
  // A refresh of a big screen reaches tmux in several writes, so a capture can show the top of a new
  // screen without its bottom: once `text` is there, wait for two equal captures (at most a second;
  // a screen that MC keeps filling never settles).
  std::string wait_for(const std::string& text, double seconds = 10) {  // seconds in Release, scaled
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(test::budget(seconds));
    std::string s;
    while (std::chrono::steady_clock::now() < end) {
      s = screen();
      if (s.find(text) != std::string::npos) return settled(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return s;
  }

 private:
  std::string settled(std::string s) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(test::budget(1));
    while (std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::string next = screen();
      if (next == s) return s;
      s = std::move(next);
    }
    return s;
  }
  static inline int next_id_ = 0;
  std::string socket_;
  fs::path cwd_;
};

// A copy of sample_data/ without prediction caches, in tmp/data.
void copy_sample_data(const test::TempDir& tmp) {
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data", tmp / "data", fs::copy_options::recursive);
  std::error_code ec;
  for (auto& e : fs::directory_iterator(tmp / "data"))
    if (e.is_directory()) fs::remove_all(e.path() / ".gazedrop", ec);
}

TEST(TmuxEndToEnd, StepMarkSaveExportQuit) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data"));
  std::string s = t.wait_for("Frame 0 / 239");
  ASSERT_NE(s.find("T1_01"), std::string::npos) << s;
  EXPECT_NE(s.find("model estimated.gdm"), std::string::npos) << s;

  t.keys("2 0 l");
  s = t.wait_for("Frame 20 / 239");
  ASSERT_NE(s.find("Frame 20 / 239"), std::string::npos) << s;
  t.keys("i 5 l o");
  s = t.wait_for("overtake 20-25 added");
  ASSERT_NE(s.find("overtake 20-25 added"), std::string::npos) << s;
  EXPECT_NE(s.find("[+] 1 unsaved"), std::string::npos) << s;

  t.keys(": w Enter");
  s = t.wait_for("saved 1 drive");
  ASSERT_NE(s.find("saved 1 drive"), std::string::npos) << s;

  t.keys("e");
  s = t.wait_for("wrote gazedrop-export/T1_01_f000025_overlay.png");
  ASSERT_NE(s.find("wrote gazedrop-export/T1_01_f000025_overlay.png"), std::string::npos) << s;

  t.keys("q");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(t.screen().find("Frame 25 / 239"), std::string::npos) << "gazedrop did not quit";

  auto labels = nlohmann::json::parse(test::read_text(tmp / "data" / "T1_01" / "labels.json"));
  bool found = false;
  for (const auto& seg : labels["segments"])
    found = found || (seg["kind"] == "overtake" && seg["start"] == 20 && seg["end"] == 26);
  EXPECT_TRUE(found) << labels.dump();
  cv::Mat png = cv::imread((tmp / "gazedrop-export" / "T1_01_f000025_overlay.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 960);  // 320 px at the default 3x
}

TEST(TmuxEndToEnd, McFillsFlagJumpEditRetrainRevert) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data"));
  std::string s = t.wait_for("MC T=50");
  ASSERT_NE(s.find("MC T=50"), std::string::npos) << "the MC job did not start:\n" << s;
  // Wait until the job panel is gone: the whole drive's uncertainty is known.
  for (int i = 0; i < 600 && t.screen().find("frames of T1_01") != std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(fs::exists(tmp / "data" / "T1_01" / ".gazedrop")) << "no prediction cache written";
  t.keys("f");
  s = t.wait_for(" by var>p95: var");
  ASSERT_NE(s.find(" by var>p95: var"), std::string::npos) << s;
  EXPECT_EQ(s.find("Frame 0 / 239"), std::string::npos) << "f did not move the cursor";
  // An edit: an overtake segment over frames 0..5.
  t.keys("g i 5 l o");
  s = t.wait_for("overtake 0-5 added");
  ASSERT_NE(s.find("overtake 0-5 added"), std::string::npos) << s;
  t.keys(": r e t r a i n Space e p o c h s = 1 Enter");
  s = t.wait_for("retrained:", 240);
  ASSERT_NE(s.find("retrained:"), std::string::npos) << s;
  EXPECT_NE(s.find("val MAE"), std::string::npos) << s;
  EXPECT_NE(s.find("before"), std::string::npos) << s;
  EXPECT_TRUE(fs::exists(tmp / "data" / "models" / "retrained-1.gdm"));
  // Until the reviewer decides, the new model runs as A beside the old one as B, and the dataset
  // keeps the old one.
  EXPECT_NE(s.find("A retrained-1.gdm  B estimated.gdm"), std::string::npos) << s;
  EXPECT_NE(s.find(":model accept | :model reject"), std::string::npos) << s;
  auto ds = nlohmann::json::parse(test::read_text(tmp / "data" / "dataset.json"));
  EXPECT_EQ(ds["model"], "models/estimated.gdm");
  auto labels = nlohmann::json::parse(test::read_text(tmp / "data" / "T1_01" / "labels.json"));
  bool found = false;
  for (const auto& seg : labels["segments"]) found = found || (seg["start"] == 0 && seg["end"] == 6);
  EXPECT_TRUE(found) << labels.dump();
  t.keys(": m o d e l Space a c c e p t Enter");
  s = t.wait_for("retrained-1.gdm is the current model");
  EXPECT_NE(s.find("retrained-1.gdm is the current model"), std::string::npos) << s;
  EXPECT_NE(s.find("model retrained-1.gdm"), std::string::npos) << "the comparison did not end:\n" << s;
  ds = nlohmann::json::parse(test::read_text(tmp / "data" / "dataset.json"));
  EXPECT_EQ(ds["model"], "models/retrained-1.gdm");
  t.keys(": m o d e l Space r e v e r t Enter");
  s = t.wait_for("back to models/estimated.gdm");
  EXPECT_NE(s.find("back to models/estimated.gdm"), std::string::npos) << s;
  ds = nlohmann::json::parse(test::read_text(tmp / "data" / "dataset.json"));
  EXPECT_EQ(ds["model"], "models/estimated.gdm");

  // A second retraining, rejected: its file goes, the old model stays current.
  t.keys(": r e t r a i n Space e p o c h s = 1 Enter");
  s = t.wait_for("A retrained-2.gdm  B estimated.gdm", 240);
  ASSERT_NE(s.find("A retrained-2.gdm  B estimated.gdm"), std::string::npos) << s;
  t.keys(": m o d e l Space r e j e c t Enter");
  s = t.wait_for("retrained-2.gdm deleted");
  EXPECT_NE(s.find("retrained-2.gdm deleted; estimated.gdm stays the current model"), std::string::npos) << s;
  EXPECT_NE(s.find("model estimated.gdm"), std::string::npos) << s;
  EXPECT_FALSE(fs::exists(tmp / "data" / "models" / "retrained-2.gdm"));
  EXPECT_FALSE(fs::exists(tmp / "data" / "models" / "retrained-2.log"));
  ds = nlohmann::json::parse(test::read_text(tmp / "data" / "dataset.json"));
  EXPECT_EQ(ds["model"], "models/estimated.gdm");
  t.keys("q");
}

TEST(TmuxEndToEnd, CompareTheTwoSampleModels) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data --compare data/models/uniform.gdm", 120, 40));
  std::string s = t.wait_for("A estimated.gdm  B uniform.gdm");
  ASSERT_NE(s.find("A estimated.gdm  B uniform.gdm"), std::string::npos) << s;
  EXPECT_NE(s.find("var A"), std::string::npos) << s;
  EXPECT_NE(s.find("var B"), std::string::npos) << s;
  // Both MC jobs finish (B's at lower priority), then the frames where the models disagree most.
  const auto jobs_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(test::budget(120));
  while (std::chrono::steady_clock::now() < jobs_end && t.screen().find("frames of T1_01") != std::string::npos)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  t.keys(": w o r s t Space 5 Space d i f f Enter");
  // The list fills in as both MC jobs reach T1_01's frames (it may open before they start, on a
  // slow build or machine: the wait above sees no job yet then).
  s = t.wait_for("A-B ", 120);
  ASSERT_NE(s.find("with the largest |A - B|"), std::string::npos) << s;
  EXPECT_NE(s.find("A-B "), std::string::npos) << s;
  t.keys("Enter");
  s = t.wait_for("A - B");
  EXPECT_NE(s.find("A - B"), std::string::npos) << s;
  EXPECT_EQ(s.find("Frame 0 / 239"), std::string::npos) << "Enter did not go to the listed frame:\n" << s;
  std::cout << "[ compare view ]\n" << s << "\n";  // the screen, for the record
  t.keys(": c o m p a r e Space o f f Enter");
  s = t.wait_for("comparison ended");
  EXPECT_NE(s.find("model estimated.gdm"), std::string::npos) << s;
  EXPECT_EQ(s.find("var B"), std::string::npos) << s;
  t.keys("q");
}

TEST(TmuxEndToEnd, At80x24TheStatsAndTheSegmentStayVisible) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data", 80, 24));
  std::string s = t.wait_for("Frame 0 / 239");
  ASSERT_NE(s.find("Frame 0 / 239"), std::string::npos) << s;
  t.keys("1 0 0 G");
  s = t.wait_for("Frame 100 / 239");
  EXPECT_NE(s.find("T1_01 (1/5)"), std::string::npos) << s;
  EXPECT_NE(s.find("Gaze vs real"), std::string::npos) << s;
  EXPECT_NE(s.find("centre blob"), std::string::npos) << s;
  EXPECT_NE(s.find("segment       overtake 28-133"), std::string::npos) << s;
  EXPECT_NE(s.find("timeline  frames 0-239"), std::string::npos) << s;
  t.keys("q");
}

TEST(TmuxEndToEnd, NotATerminalPointsToTheHeadlessCommands) {
  auto r = test::run(std::string(GAZEDROP_BIN) + " review " +
                     test::shell_quote((fs::path(GAZEDROP_SOURCE_DIR) / "sample_data").string()) + " < /dev/null");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("needs a terminal"), std::string::npos) << r.err;
}

TEST(TmuxEndToEnd, DumbTerminalIsExplained) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start("env TERM=dumb " + std::string(GAZEDROP_BIN) + " review " +
                      test::shell_quote((fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T2_01").string())));
  std::string s = t.wait_for("cannot move the cursor");
  EXPECT_NE(s.find("TERM=dumb cannot move the cursor"), std::string::npos) << s;
}

// kill -TERM (a closing terminal, a logout): the terminal is handed back sane and the edit made just
// before is in the journal, so `gazedrop info` counts it and the next session replays it.
TEST(TmuxEndToEnd, SigtermRestoresTheTerminalAndKeepsTheEdit) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T2_01", tmp / "T2_01", fs::copy_options::recursive);
  fs::remove_all(tmp / "T2_01" / ".gazedrop");
  Tmux t(tmp.path());
  ASSERT_TRUE(
      t.start(std::string(GAZEDROP_BIN) + " review T2_01; echo exit=$?; stty -a | tr '\\n' ' '; echo; echo stty-end"));
  ASSERT_NE(t.wait_for("Frame 0").find("Frame 0"), std::string::npos);
  t.keys("3 0 l i 2 0 l o");  // an overtake segment 30..50, journaled, not saved
  ASSERT_NE(t.wait_for("1 unsaved").find("1 unsaved"), std::string::npos) << t.screen();
  auto first_line = [](std::string v) { return v.substr(0, v.find('\n')); };
  const std::string shell = first_line(test::run(t.base() + " display -p -t e2e '#{pane_pid}'").out);
  const std::string pid = first_line(test::run("pgrep -P " + shell).out);
  ASSERT_FALSE(pid.empty()) << "no child of the pane's shell " << shell;
  ASSERT_EQ(test::run("kill -TERM " + pid).exit_code, 0);
  // Not "exit=": stty's line comes after it, and a capture between the two lacks it.
  t.wait_for("stty-end");
  const std::string s = test::run(t.base() + " capture-pane -p -J -t e2e").out;  // -J: stty's long line unwrapped
  ASSERT_NE(s.find("exit="), std::string::npos) << s;
  // Canonical mode and echo are back on: the shell after gazedrop gets a usable terminal.
  EXPECT_NE(s.find(" icanon"), std::string::npos) << s;
  EXPECT_EQ(s.find("-icanon"), std::string::npos) << s;
  EXPECT_EQ(s.find("-echo "), std::string::npos) << s;
  auto info = test::run(std::string(GAZEDROP_BIN) + " info " + test::shell_quote((tmp / "T2_01").string()));
  EXPECT_NE(info.out.find("1 unsaved edits in labels.journal"), std::string::npos) << info.out;
}

// SIGTERM or SIGHUP (a closed terminal) while a retraining runs and the MC worker computes: the
// process exits within seconds, its training child is gone, the partial model is deleted and the
// drives' locks are free.
class SignalDuringRetrain : public ::testing::TestWithParam<const char*> {};

TEST_P(SignalDuringRetrain, ExitsPromptlyAndLeavesNothingBehind) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data; echo exit=$?"));
  ASSERT_NE(t.wait_for("MC T=50").find("MC T=50"), std::string::npos) << t.screen();
  t.keys(": r e t r a i n Space e p o c h s = 5 0 0 Enter");
  ASSERT_NE(t.wait_for("retraining retrained-1.gdm").find("retraining retrained-1.gdm"), std::string::npos)
      << t.screen();
  auto first_line = [](std::string v) { return v.substr(0, v.find('\n')); };
  const std::string shell = first_line(test::run(t.base() + " display -p -t e2e '#{pane_pid}'").out);
  const std::string pid = first_line(test::run("pgrep -P " + shell).out);
  ASSERT_FALSE(pid.empty());
  const std::string child = first_line(test::run("pgrep -P " + pid).out);
  ASSERT_FALSE(child.empty()) << "no training child";
  // Until its first epoch is saved (then a half-written model exists), or a minute.
  for (int i = 0; i < 600 && !fs::exists(tmp / "data" / "models" / "retrained-1.gdm"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(test::run(std::string("kill -") + GetParam() + " " + pid).exit_code, 0);
  const std::string s = t.wait_for("exit=", 10);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_NE(s.find("exit="), std::string::npos) << "gazedrop did not exit on SIG" << GetParam() << ":\n" << s;
  EXPECT_LT(took, 6.0);
  EXPECT_NE(test::run("kill -0 " + child).exit_code, 0) << "the training child " << child << " is still running";
  EXPECT_FALSE(fs::exists(tmp / "data" / "models" / "retrained-1.gdm")) << "the partial model was left";
  for (auto& e : fs::directory_iterator(tmp / "data"))
    if (fs::exists(e.path() / "drive.json")) {
      try {
        DriveLock::acquire(e.path());
      } catch (const InputError& err) {
        ADD_FAILURE() << "still locked: " << err.what();
      }
    }
}

INSTANTIATE_TEST_SUITE_P(Signals, SignalDuringRetrain, ::testing::Values("TERM", "HUP"));

TEST(TmuxEndToEnd, ACorruptJournalIsNamedOnTheStatusLine) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T2_01", tmp / "T2_01", fs::copy_options::recursive);
  fs::remove(tmp / "T2_01" / "labels.json");
  fs::copy_file(fs::path(GAZEDROP_TESTDATA) / "labels" / "corrupt_middle.journal", tmp / "T2_01" / "labels.journal");
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review T2_01"));
  std::string s = t.wait_for("unreadable line");
  EXPECT_NE(s.find("T2_01: labels.journal: 1 unreadable line (3)"), std::string::npos) << s;
  EXPECT_NE(s.find("labels.journal.corrupt-1"), std::string::npos) << s;
  EXPECT_TRUE(fs::exists(tmp / "T2_01" / "labels.journal.corrupt-1"));
  t.keys("q");
}

// An exclude inside an overtake (T2_01's overtake runs over frames 51..196): X cuts it out, u gives
// the overtake back whole, Ctrl-r cuts again; after :q! the reopened drive says what the journal
// gave back, and :w writes the cut into labels.json.
TEST(TmuxEndToEnd, ExcludeInsideAnOvertakeIsCutOutAndSaved) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T2_01", tmp / "T2_01", fs::copy_options::recursive);
  fs::remove_all(tmp / "T2_01" / ".gazedrop");
  {
    Tmux t(tmp.path());
    ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review T2_01"));
    ASSERT_NE(t.wait_for("Frame 0 / 239").find("Frame 0 / 239"), std::string::npos) << t.screen();
    t.keys("7 0 l i 1 0 l X");
    std::string s = t.wait_for("exclude 70-80 added");
    ASSERT_NE(s.find("exclude 70-80 added, cut out of overtake 51-196"), std::string::npos) << s;
    EXPECT_NE(s.find("[+] 1 unsaved"), std::string::npos) << s;
    t.keys("u");
    s = t.wait_for("undid: exclude 70-80");
    ASSERT_NE(s.find("undid: exclude 70-80"), std::string::npos) << s;
    EXPECT_NE(s.find("overtake 51-196"), std::string::npos) << s;  // the segment under the cursor, whole
    t.keys("C-r");
    s = t.wait_for("redid: exclude 70-80");
    ASSERT_NE(s.find("redid: exclude 70-80"), std::string::npos) << s;
    EXPECT_NE(s.find("[+] 1 unsaved"), std::string::npos) << s;  // three journal entries, one net edit
    t.keys(": q ! Enter");
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(t.screen().find("Frame 80 / 239"), std::string::npos) << "gazedrop did not quit";
  }
  EXPECT_FALSE(fs::exists(tmp / "T2_01" / "labels.json"));
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review T2_01"));
  std::string s = t.wait_for("recovered");
  ASSERT_NE(s.find("T2_01: 1 edit recovered from labels.journal (:w saves them)"), std::string::npos) << s;
  t.keys(": w Enter");
  s = t.wait_for("saved 1 drive");
  ASSERT_NE(s.find("saved 1 drive"), std::string::npos) << s;
  t.keys("q");
  auto labels = nlohmann::json::parse(test::read_text(tmp / "T2_01" / "labels.json"));
  const nlohmann::json want = nlohmann::json::parse(R"([{"kind":"overtake","start":51,"end":70},
    {"kind":"exclude","start":70,"end":81},{"kind":"overtake","start":81,"end":197}])");
  EXPECT_EQ(labels["segments"], want) << labels.dump();
}

// Counts on motions and each drive's own position, on two drives (no dataset: no model, no MC
// job). T1_01's segments start at 28 and 211.
TEST(TmuxEndToEnd, CountsOnMotionsAndEachDriveKeepsItsFrame) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  for (const char* d : {"T1_01", "T2_01"}) {
    fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / d, tmp / d, fs::copy_options::recursive);
    fs::remove_all(tmp / d / ".gazedrop");
  }
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review T1_01 T2_01"));
  std::string s = t.wait_for("Frame 0 / 239");
  ASSERT_NE(s.find("gazedrop  T1_01"), std::string::npos) << s;
  t.keys("4 2 G");
  s = t.wait_for("Frame 42 / 239");
  ASSERT_NE(s.find("Frame 42 / 239"), std::string::npos) << "42G did not go to frame 42:\n" << s;
  t.keys("g 2 ]");
  s = t.wait_for("Frame 211 / 239");
  ASSERT_NE(s.find("Frame 211 / 239"), std::string::npos) << "2] did not go to the second segment:\n" << s;
  t.keys("4 2 G Tab");
  s = t.wait_for("gazedrop  T2_01");
  ASSERT_NE(s.find("Frame 0 / 239"), std::string::npos) << s;
  t.keys("1 0 0 G");
  s = t.wait_for("Frame 100 / 239");
  ASSERT_NE(s.find("Frame 100 / 239"), std::string::npos) << s;
  t.keys("Tab");
  s = t.wait_for("gazedrop  T1_01");
  EXPECT_NE(s.find("Frame 42 / 239"), std::string::npos) << "T1_01 did not keep its frame:\n" << s;
  t.keys("BTab");
  s = t.wait_for("gazedrop  T2_01");
  EXPECT_NE(s.find("Frame 100 / 239"), std::string::npos) << "T2_01 did not keep its frame:\n" << s;
  t.keys("q");
}

// Bad data is shown, not hidden (docs/review-tui.md, "Bad data"): T1_01 with a bad row (frame 3) and
// a missing image (frame 7) opens with both marked and steppable; T2_01, whose drive.json is not
// JSON, is listed greyed with its reason; the warnings are printed once the screen is restored.
TEST(TmuxEndToEnd, BadFramesAreMarkedAndAnUnopenableDriveIsGreyedWithItsReason) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  copy_sample_data(tmp);
  const fs::path csv = tmp / "data" / "T1_01" / "frames.csv";
  std::string text = test::read_text(csv);
  const auto row3 = text.find("\n3,") + 1;
  text.replace(row3, text.find('\n', row3) - row3, "3,0.3,oops,25,0,0");
  test::write_text(csv, text);
  fs::remove(tmp / "data" / "T1_01" / "frames" / "000007.png");
  test::write_text(tmp / "data" / "T2_01" / "drive.json", "{\"format\": ");
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data; echo exit=$?"));
  std::string s = t.wait_for("Frame 0 / 239");
  ASSERT_NE(s.find("Frame 0 / 239"), std::string::npos) << s;
  EXPECT_NE(s.find("! 2 bad frames"), std::string::npos) << s;
  const auto segs = s.find("segs");
  ASSERT_NE(segs, std::string::npos) << s;
  EXPECT_NE(s.substr(segs, s.find('\n', segs) - segs).find('!'), std::string::npos) << s;
  EXPECT_NE(s.find("cannot be opened"), std::string::npos) << "T2_01 is not in the drive list:\n" << s;

  t.keys("3 l");
  s = t.wait_for("Frame 3 / 239");
  ASSERT_NE(s.find("Frame 3 / 239"), std::string::npos) << s;
  EXPECT_NE(s.find("bad frame 3: "), std::string::npos) << s;  // the status line
  EXPECT_NE(s.find("bad frame: "), std::string::npos) << s;    // the frame view
  EXPECT_NE(s.find("steering"), std::string::npos) << s;
  t.keys("l");
  s = t.wait_for("Frame 4 / 239");
  ASSERT_NE(s.find("Frame 4 / 239"), std::string::npos) << s;
  EXPECT_EQ(s.find("bad frame: "), std::string::npos) << s;
  t.keys("3 l");
  s = t.wait_for("Frame 7 / 239");
  ASSERT_NE(s.find("Frame 7 / 239"), std::string::npos) << s;
  EXPECT_NE(s.find("000007.png"), std::string::npos) << s;
  t.keys("l");  // and on past it
  s = t.wait_for("Frame 8 / 239");
  ASSERT_NE(s.find("Frame 8 / 239"), std::string::npos) << s;

  t.keys("Tab");
  s = t.wait_for("T2_01 cannot be opened");
  ASSERT_NE(s.find("T2_01 cannot be opened: "), std::string::npos) << s;
  EXPECT_NE(s.find("drive.json"), std::string::npos) << s;
  t.keys("l");  // no frames to step: it says so, nothing breaks
  s = t.wait_for("Tab goes to the next drive");
  EXPECT_NE(s.find("Tab goes to the next drive"), std::string::npos) << s;
  t.keys("Tab");
  s = t.wait_for("gazedrop  T3_01");
  ASSERT_NE(s.find("Frame 0 / 239"), std::string::npos) << s;

  t.keys("q");
  s = t.wait_for("exit=");
  ASSERT_NE(s.find("exit=0"), std::string::npos) << "gazedrop did not quit:\n" << s;
  EXPECT_NE(s.find("warnings while opening:"), std::string::npos) << s;
  EXPECT_NE(s.find("frames.csv:5: steering: warning: expected a finite number, found 'oops'"), std::string::npos) << s;
}

// The regular files in a folder (0 when it does not exist).
long files_in(const fs::path& dir) {
  std::error_code ec;
  long n = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) n += e.is_regular_file();
  return n;
}

// Waits (scaled) until the export folder holds a file: the export has begun writing.
bool export_started(const fs::path& dir, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(test::budget(seconds));
  while (std::chrono::steady_clock::now() < end) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".png") return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// :cancel JOB on each job in turn, in a real terminal: the MC job (gone from the Jobs panel, and it
// does not come back), an E export (its files so far stay), a retraining (its partial model deleted).
TEST(TmuxEndToEnd, CancelEachJobByName) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data"));
  std::string s = t.wait_for("frames of T1_01");
  ASSERT_NE(s.find("frames of T1_01"), std::string::npos) << "the MC job did not start:\n" << s;
  t.keys(": c a n c e l Space m c Enter");
  s = t.wait_for("cancelling the MC job");
  ASSERT_NE(s.find("cancelling the MC job"), std::string::npos) << s;
  // The panel line goes within a poll or two and stays gone.
  auto gone = [&](const std::string& text, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(test::budget(seconds));
    while (std::chrono::steady_clock::now() < end) {
      if (t.screen().find(text) == std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  };
  EXPECT_TRUE(gone("frames of T1_01", 3)) << t.screen();
  std::this_thread::sleep_for(std::chrono::duration<double>(test::budget(1.0)));
  EXPECT_EQ(t.screen().find("frames of T1_01"), std::string::npos) << "the MC job came back:\n" << t.screen();

  t.keys("3 0 G E");  // T1_01's first segment starts at 28: its overlays and timeline
  s = t.wait_for("exporting into");
  ASSERT_NE(s.find("exporting into"), std::string::npos) << s;
  ASSERT_TRUE(export_started(tmp / "gazedrop-export", 10));
  t.keys(": c a n c e l Space e x p o r t Enter");
  s = t.wait_for("export cancelled", 5);
  ASSERT_NE(s.find("export cancelled"), std::string::npos) << s;
  const long written = files_in(tmp / "gazedrop-export");
  EXPECT_GT(written, 0);
  EXPECT_LT(written, 147) << "the export ran to its end";

  t.keys(": r e t r a i n Space e p o c h s = 5 0 0 Enter");
  s = t.wait_for("training", 30);
  ASSERT_NE(s.find("Retrain retrained-1.gdm"), std::string::npos) << s;
  t.keys(": c a n c e l Space r e t r a i n Enter");
  s = t.wait_for("cancelling the retraining");
  ASSERT_NE(s.find("cancelling the retraining"), std::string::npos) << s;
  s = t.wait_for("cancelled", 10);
  EXPECT_TRUE(gone("Retrain retrained-1.gdm  training", 10)) << t.screen();
  EXPECT_FALSE(fs::exists(tmp / "data" / "models" / "retrained-1.gdm"));
  t.keys(": q ! Enter");
}

// q during an E export: asked, then quitting returns within a bounded time (the export stops before
// its next frame), stderr says what is being stopped, and the files written stay.
TEST(TmuxEndToEnd, QuitDuringAnExportReturnsPromptly) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  copy_sample_data(tmp);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review data; echo exit=$?"));
  ASSERT_NE(t.wait_for("Frame 0 / 239").find("Frame 0 / 239"), std::string::npos) << t.screen();
  t.keys("3 0 G E");
  std::string s = t.wait_for("exporting into");
  ASSERT_NE(s.find("exporting into"), std::string::npos) << s;
  ASSERT_TRUE(export_started(tmp / "gazedrop-export", 10));
  t.keys("q");
  s = t.wait_for("Quit?");
  ASSERT_NE(s.find("Running: an export ("), std::string::npos) << s;
  EXPECT_NE(s.find("quitting stops it before its next frame"), std::string::npos) << s;
  EXPECT_NE(s.find("y  cancel the jobs and quit"), std::string::npos) << s;
  const auto t0 = std::chrono::steady_clock::now();
  t.keys("y");
  s = t.wait_for("exit=", 10);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_NE(s.find("exit=0"), std::string::npos) << "gazedrop did not quit:\n" << s;
  EXPECT_LT(took, test::budget(3.0)) << "the quit waited for the export";
  EXPECT_NE(s.find("gazedrop: stopping an export"), std::string::npos) << s;
  const long written = files_in(tmp / "gazedrop-export");
  EXPECT_GT(written, 0);
  EXPECT_LT(written, 147) << "the export ran to its end before the quit";
}

TEST(TmuxEndToEnd, TinyTerminalSaysSoAndQuits) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed";
  test::TempDir tmp;
  fs::copy(fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T2_01", tmp / "T2_01", fs::copy_options::recursive);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review T2_01"));
  t.wait_for("Frame 0");
  test::run(t.base() + " resize-window -t e2e -x 50 -y 12");
  std::string s = t.wait_for("terminal too small");
  EXPECT_NE(s.find("terminal too small"), std::string::npos) << s;
  test::run(t.base() + " resize-window -t e2e -x 160 -y 50");
  s = t.wait_for("Frame 0");
  EXPECT_NE(s.find("Frame 0"), std::string::npos) << s;
  t.keys("q");
}

}  // namespace

namespace {

// A video drive, made as a user would (OpenCV writes sample T1_01's frames as an MJPG AVI, and
// `import video` takes it with its steering table), reviewed in the terminal: the frames step and
// jump, and each shows the video's picture (the frame area differs between frames).
TEST(TmuxEndToEnd, AVideoDriveStepsAndJumps) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  test::TempDir tmp;
  const fs::path src = fs::path(GAZEDROP_SOURCE_DIR) / "sample_data" / "T1_01";
  cv::VideoWriter vw((tmp / "t1.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                     cv::Size(320, 160));
  ASSERT_TRUE(vw.isOpened());
  for (int i = 0; i < 240; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    cv::Mat f = cv::imread((src / "frames" / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(f.empty()) << name;
    vw.write(f);
  }
  vw.release();
  auto imp = test::run(std::string(GAZEDROP_BIN) + " import video " + test::q(tmp / "t1.avi") + " --out " +
                       test::q(tmp / "V1") + " --steering " + test::q(src / "frames.csv") + " --quiet");
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(std::string(GAZEDROP_BIN) + " review V1", 120, 40));
  std::string s = t.wait_for("Frame 0 / 239");
  ASSERT_NE(s.find("Frame 0 / 239"), std::string::npos) << s;
  // The frame's half-block cells with their colours, below the title bar, each row up to the gap
  // before the panels: every cell as its character and the 256-colour foreground and background in
  // effect (tmux writes a colour only where it changes, so the raw escapes differ with the text beside).
  auto picture = [&] {
    const std::string e = test::run(t.base() + " capture-pane -e -p -t e2e").out;
    std::string out, fg = "-", bg = "-";
    int row = 0, spaces = 0;
    bool in_picture = false;
    for (std::size_t i = 0; i < e.size() && row <= 16; ++i) {
      if (e[i] == '\n') {
        ++row, spaces = 0, in_picture = row >= 1;
        out += '\n';
        continue;
      }
      if (e[i] == '\x1b' && i + 1 < e.size() && e[i + 1] == '[') {
        const std::size_t m = e.find('m', i);
        const std::string code = e.substr(i + 2, m - i - 2);
        if (code == "0" || code == "39") fg = "-";
        if (code == "0" || code == "49") bg = "-";
        if (code.rfind("38;5;", 0) == 0) fg = code.substr(5);
        if (code.rfind("48;5;", 0) == 0) bg = code.substr(5);
        i = m;
        continue;
      }
      spaces = e[i] == ' ' ? spaces + 1 : 0;
      if (spaces >= 4) in_picture = false;
      if (in_picture && row >= 1 && (static_cast<unsigned char>(e[i]) & 0xC0) != 0x80) out += fg + "/" + bg + " ";
    }
    return out;
  };
  const std::string first = picture();
  t.keys("l");
  s = t.wait_for("Frame 1 / 239");
  t.keys("1 5 0 G");
  s = t.wait_for("Frame 150 / 239");
  ASSERT_NE(s.find("Frame 150 / 239"), std::string::npos) << s;
  EXPECT_NE(picture(), first) << "frame 150 shows the same picture as frame 0";
  EXPECT_NE(s.find("human"), std::string::npos) << s;
  t.keys("g");
  s = t.wait_for("Frame 0 / 239");
  EXPECT_EQ(picture(), first) << "back at frame 0, another picture";
  t.keys("q");
}

// The drives without frames that the importers make from the real DATAD and DR(eye)VE files open,
// step and say that they have no images.
TEST(TmuxEndToEnd, FramelessDatadAndDreyeveDrivesOpen) {
  if (test::run("command -v tmux").exit_code != 0) GTEST_SKIP() << "tmux is not installed (tools/setup.sh installs it)";
  const char* env = std::getenv("GAZEDROP_REALDATA");
  const fs::path real = env ? fs::path(env) : fs::path(GAZEDROP_REALDATA);
  if (!fs::exists(real / "datad" / "feature_0.csv") || !fs::exists(real / "dreyeve" / "01" / "etg_samples.txt"))
    GTEST_SKIP() << real << " lacks datad/feature_0.csv or dreyeve/01 (../shared/realdata beside the source tree)";
  test::TempDir tmp;
  const std::string bin = GAZEDROP_BIN;
  ASSERT_EQ(test::run(bin + " import datad " + test::q(real / "datad" / "feature_0.csv") + " --out " +
                      test::q(tmp / "data" / "DATAD") + " --frame-size 5760x1010 --quiet")
                .exit_code,
            0);
  ASSERT_EQ(test::run(bin + " import dreyeve " + test::q(real / "dreyeve" / "01") + " --out " +
                      test::q(tmp / "data" / "DR01") + " --quiet")
                .exit_code,
            0);
  Tmux t(tmp.path());
  ASSERT_TRUE(t.start(bin + " review data/DATAD data/DR01", 120, 40));
  std::string s = t.wait_for("Frame 0 / 561");
  ASSERT_NE(s.find("Frame 0 / 561"), std::string::npos) << s;
  t.keys("1 0 0 G");
  s = t.wait_for("Frame 100 / 561");
  EXPECT_NE(s.find("Frame 100 / 561"), std::string::npos) << s;
  t.keys("Tab");
  s = t.wait_for("Frame 0 / 7499");
  ASSERT_NE(s.find("Frame 0 / 7499"), std::string::npos) << s;
  t.keys("5 0 0 0 G");
  s = t.wait_for("Frame 5000 / 7499");
  EXPECT_NE(s.find("Frame 5000 / 7499"), std::string::npos) << s;
  std::cout << "[ DR(eye)VE run 01 without frames, frame 5000 ]\n" << s << std::flush;
  t.keys("q");
}

}  // namespace
