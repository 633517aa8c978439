// Bad data in the review TUI (docs/review-tui.md, "Bad data"): a drive with bad frames opens with
// them marked and steppable, the MC job skips them and completes the others, and a drive that
// cannot be opened is listed greyed with its reason and takes no frame action.
#include <curses.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "app/tui/controller.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"
#include "views/screen.hpp"
#include "views/text_canvas.hpp"

using namespace gd;
namespace fs = std::filesystem;

// A named namespace: the unity build compiles the suite's files together.
namespace bad_data_test {

// Line `n` (1-based) of `file` replaced by `text`.
void set_line(const fs::path& file, int n, const std::string& text) {
  std::string s = test::read_text(file), out;
  int line = 1;
  for (std::size_t pos = 0; pos < s.size(); ++line) {
    auto nl = s.find('\n', pos);
    out += (line == n ? text : s.substr(pos, nl - pos)) + "\n";
    pos = nl + 1;
  }
  test::write_text(file, out);
}

// Field `k` of line `n` of frames.csv replaced by `value`.
void set_field(const fs::path& file, int n, std::size_t k, const std::string& value) {
  std::string s = test::read_text(file);
  std::size_t pos = 0;
  for (int line = 1; line < n; ++line) pos = s.find('\n', pos) + 1;
  const std::string row = s.substr(pos, s.find('\n', pos) - pos);
  std::vector<std::string> fields;
  std::string f, joined;
  for (char ch : row + ",")
    if (ch == ',') {
      fields.push_back(f);
      f.clear();
    } else {
      f += ch;
    }
  fields.at(k) = value;
  for (const auto& x : fields) joined += (joined.empty() ? "" : ",") + x;
  set_line(file, n, joined);
}

// Frame 5: a steering that is not a number; frame 12: no image; frame 20: a row of two fields.
void damage(const fs::path& drive) {
  set_field(drive / "frames.csv", 7, 2, "abc");
  fs::remove(drive / "frames" / "000012.png");
  set_line(drive / "frames.csv", 22, "20,2.0");
}

using Clock = std::chrono::steady_clock;
double elapsed_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

struct BadDataTest : ::testing::Test {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  std::optional<app::ReviewSession> session;
  ui::AppState state;
  std::optional<app::Controller> ctl;
  Problems warnings;

  // T1_01 with bad frames, T2_01 whose drive.json is not JSON, T3_01 without drive.json.
  void SetUp() override {
    fixture::FixtureOptions o;
    fixture::write_fixture_drive(ds / "T1_01", o);
    damage(ds / "T1_01");
    o.track = "T2";
    fixture::write_fixture_drive(ds / "T2_01", o);
    test::write_text(ds / "T2_01" / "drive.json", "{\"format\": ");
    o.track = "T3";
    fixture::write_fixture_drive(ds / "T3_01", o);
    fs::remove(ds / "T3_01" / "drive.json");
  }
  void open() {
    session.emplace(app::ReviewSession::open({ds}, warnings, {false}));
    ctl.emplace(*session, state, ui::Keymap::defaults());
  }
  void keys(const std::string& s) {
    for (char c : s) ctl->on_key(c == '\n' ? '\r' : c);
  }
  std::string screen(int w = 120, int h = 40) {
    ui::TextCanvas c(w, h);
    ui::draw_screen(c, state, ctl->keymap());
    return c.str();
  }
  // The timeline's segments row (the one labelled "segs").
  std::string segments_row(const std::string& s) {
    auto at = s.find("segs");
    return at == std::string::npos ? "" : s.substr(at, s.find('\n', at) - at);
  }
};

TEST_F(BadDataTest, ADriveWithBadFramesOpensWithThemMarkedAndSteppable) {
  open();
  ASSERT_EQ(state.drives.size(), 3u);
  ASSERT_EQ(state.active, 0);
  const ui::DriveState& d = *state.drive();
  ASSERT_EQ(d.name, "T1_01");
  EXPECT_TRUE(d.open_error.empty());
  ASSERT_EQ(d.frames, 40);  // the bad row is a placeholder: the frames after it keep their numbers
  ASSERT_EQ(d.bad_frames.size(), 3u);
  EXPECT_NE(d.bad_frames.at(5).find("frames.csv:7: steering: expected a finite number, found 'abc'"), std::string::npos)
      << d.bad_frames.at(5);
  EXPECT_NE(d.bad_frames.at(12).find("000012.png"), std::string::npos) << d.bad_frames.at(12);
  EXPECT_NE(d.bad_frames.at(20).find("frames.csv:22"), std::string::npos) << d.bad_frames.at(20);
  EXPECT_TRUE(std::isnan(d.steering[5]));
  EXPECT_TRUE(std::isnan(d.steering[20]));
  EXPECT_FALSE(std::isnan(d.steering[21]));
  EXPECT_GE(warnings.warning_count(), 3u);

  std::string s = screen();
  EXPECT_NE(s.find("! 3 bad frames"), std::string::npos) << s;
  // Each bad frame is a run of '!' (a frame spans several columns of a short drive).
  const std::string segs = segments_row(s);
  int runs = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) runs += segs[i] == '!' && (i == 0 || segs[i - 1] != '!');
  EXPECT_EQ(runs, 3) << segs;

  keys("5l");  // onto the bad row
  EXPECT_EQ(state.cursor, 5);
  EXPECT_NE(state.frame.bad_reason.find("steering"), std::string::npos);
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("bad frame 5: "), std::string::npos) << state.message;
  s = screen();
  EXPECT_NE(s.find("bad frame: "), std::string::npos) << s;
  EXPECT_NE(s.find("Frame 5 / 39"), std::string::npos) << s;
  keys("l");  // and off it
  EXPECT_EQ(state.cursor, 6);
  EXPECT_TRUE(state.frame.bad_reason.empty());
  EXPECT_FALSE(state.frame.image.empty());
  EXPECT_EQ(screen().find("bad frame: "), std::string::npos);
  keys("6l");  // the frame without an image: its reason, no picture
  EXPECT_EQ(state.cursor, 12);
  EXPECT_TRUE(state.frame.image.empty());
  EXPECT_NE(state.frame.bad_reason.find("000012.png"), std::string::npos) << state.frame.bad_reason;
  keys("10l");  // across the bad row 20 in one motion, and back over it frame by frame
  EXPECT_EQ(state.cursor, 22);
  for (long want = 21; want >= 19; --want) {
    keys("h");
    EXPECT_EQ(state.cursor, want);
    EXPECT_EQ(state.frame.bad_reason.empty(), want != 20) << want;
  }
  keys("G");
  EXPECT_EQ(state.cursor, 39);
  // An edit over a bad frame is an edit like any other.
  keys(":18\ni4lo");
  EXPECT_NE(state.message.find("overtake 18-22 added"), std::string::npos) << state.message;
}

TEST_F(BadDataTest, AnUnopenableDriveIsListedGreyedWithItsReasonAndTakesNoFrameAction) {
  open();
  ASSERT_EQ(state.drives.size(), 3u);
  EXPECT_EQ(state.drives[1].name, "T2_01");
  EXPECT_EQ(state.drives[2].name, "T3_01");
  EXPECT_NE(state.drives[1].open_error.find("drive.json"), std::string::npos) << state.drives[1].open_error;
  EXPECT_NE(state.drives[2].open_error.find("drive.json"), std::string::npos) << state.drives[2].open_error;
  EXPECT_EQ(state.drives[1].frames, 0);
  std::string s = screen();
  EXPECT_NE(s.find("T2_01"), std::string::npos) << s;
  EXPECT_NE(s.find("cannot be opened"), std::string::npos) << s;

  keys("7l");
  ASSERT_EQ(state.cursor, 7);
  ctl->on_key('\t');
  ASSERT_EQ(state.active, 1);
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("T2_01 cannot be opened: "), std::string::npos) << state.message;
  EXPECT_NE(state.message.find("drive.json"), std::string::npos) << state.message;
  // Every key and command that needs frames says why instead, and nothing indexes a frame.
  const std::string tried = "lhLHgG f F [ ] i o X s I O x k u e E z Z ";
  for (char k : tried) {
    if (k == ' ') continue;
    ctl->on_key(k);
    EXPECT_EQ(state.cursor, 0) << k;
    EXPECT_NE(state.message.find("cannot be opened"), std::string::npos) << k << ": " << state.message;
  }
  ctl->on_key(KEY_NPAGE);
  ctl->on_key(' ');
  EXPECT_FALSE(state.playing);
  EXPECT_FALSE(ctl->on_tick(1e9));
  for (const char* c : {":12\n", ":t 1.5\n", ":worst\n", ":split\n", ":retrain\n"}) {
    keys(c);
    EXPECT_NE(state.message.find("cannot be opened"), std::string::npos) << c << ": " << state.message;
    EXPECT_EQ(state.mode, ui::Mode::normal) << c;
  }
  ctl->on_mouse({app::MouseEvent::Kind::click, 60, 35}, 120, 40);
  ctl->on_mouse({app::MouseEvent::Kind::wheel_down, 60, 35}, 120, 40);
  ctl->poll_jobs();
  ctl->fill_gaze_stats(1e9, 0.01);
  for (auto [w, h] : {std::pair{80, 24}, std::pair{100, 30}, std::pair{160, 50}}) {
    s = screen(w, h);
    EXPECT_NE(s.find("cannot be opened"), std::string::npos) << w << "x" << h << "\n" << s;
  }
  EXPECT_NE(screen().find("[cannot be opened]"), std::string::npos);
  ctl->on_key('\t');  // the next one, also unopenable: no drive.json at all
  ASSERT_EQ(state.active, 2);
  EXPECT_NE(state.message.find("T3_01 cannot be opened: "), std::string::npos) << state.message;
  EXPECT_NE(state.message.find("drive.json"), std::string::npos) << state.message;
  ctl->on_key('\t');  // back around to the good drive, on the frame it had
  ASSERT_EQ(state.active, 0);
  EXPECT_EQ(state.cursor, 7);
  EXPECT_FALSE(state.frame.image.empty());
  // The quit does not ask for an unopenable drive (it has no edits) and ends.
  keys("q");
  EXPECT_TRUE(ctl->quit());
}

TEST_F(BadDataTest, NothingOpenableIsStillRefusedWithEveryReason) {
  fs::remove_all(ds / "T1_01");
  Problems p;
  try {
    app::ReviewSession::open({ds}, p, {false});
    ADD_FAILURE() << "opened a dataset of drives that cannot be opened";
  } catch (const InputError& e) {
    const std::string all = e.problems().str();
    EXPECT_NE(all.find("no drive could be opened"), std::string::npos) << all;
    EXPECT_NE(all.find("T2_01"), std::string::npos) << all;
    EXPECT_NE(all.find("T3_01"), std::string::npos) << all;
  }
}

// The MC job over a drive with bad frames (and one image that turns out undecodable only when read):
// it completes the other frames, leaves the bad ones unknown and marks the undecodable one bad.
TEST(BadDataJobs, TheMcJobSkipsBadFramesAndCompletesTheOthers) {
  test::TempDir tmp;
  fs::path ds = tmp / "ds";
  fixture::write_fixture_drive(ds / "T1_01");
  test::write_text(ds / "dataset.json", R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[]})");
  auto t = test::run(std::string(GAZEDROP_BIN) + " train " + test::shell_quote(ds.string()) +
                     " --epochs 1 --batch 16 --out " + test::shell_quote((ds / "models" / "m.gdm").string()));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  test::write_text(ds / "dataset.json",
                   R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm"})");
  damage(ds / "T1_01");
  test::write_text(ds / "T1_01" / "frames" / "000030.png", "not a PNG at all");
  Problems p;
  app::ReviewSession session = app::ReviewSession::open({ds}, p, {false});
  ui::AppState state;
  app::Controller ctl(session, state, ui::Keymap::defaults());
  ASSERT_TRUE(ctl.load_model(session.model_path())) << state.message;
  const auto t0 = Clock::now();
  bool done = false;
  while (!done && elapsed_since(t0) < test::budget(60)) {
    ctl.poll_jobs();
    done = state.jobs.empty();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(done) << "the MC job did not complete";
  const ui::DriveState& d = *state.drive();
  for (long f = 0; f < 40; ++f) {
    const bool bad = f == 5 || f == 12 || f == 20 || f == 30;
    EXPECT_EQ(std::isnan(d.results[static_cast<std::size_t>(f)].mc_var), bad) << "frame " << f;
  }
  ASSERT_EQ(d.bad_frames.count(30), 1u) << "the undecodable image was not marked bad";
  EXPECT_NE(d.bad_frames.at(30).find("000030.png"), std::string::npos) << d.bad_frames.at(30);
}

}  // namespace bad_data_test
