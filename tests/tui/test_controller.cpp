// The review TUI's controller without a terminal: keys -> actions -> label edits -> saved files.
#include <curses.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "app/tui/controller.hpp"
#include "core/labels/label_store.hpp"
#include "core/nn/gaze_model.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"
#include "views/screen.hpp"
#include "views/text_canvas.hpp"
#include "views/timeline_view.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

struct ControllerTest : ::testing::Test {
  test::TempDir tmp;
  std::optional<app::ReviewSession> session;
  ui::AppState state;
  std::optional<app::Controller> ctl;

  void open(std::vector<fs::path> paths) {
    Problems p;
    session.emplace(app::ReviewSession::open(paths, p, {false}));
    ctl.emplace(*session, state, ui::Keymap::defaults());
  }
  void SetUp() override {
    fixture::write_fixture_drive(tmp / "T1_01");  // 40 frames, overtake_button on 10..19
    open({tmp / "T1_01"});
  }
  void keys(const std::string& s) {
    for (char c : s) ctl->on_key(c == '\n' ? '\r' : c);
  }
  nlohmann::json saved() { return nlohmann::json::parse(test::read_text(tmp / "T1_01" / "labels.json")); }
  std::string screen(int w = 120, int h = 40) {
    ui::TextCanvas c(w, h);
    ui::draw_screen(c, state, ctl->keymap());
    return c.str();
  }
};

TEST_F(ControllerTest, StepsStopAtTheEndsAndCountsRepeat) {
  keys("h");
  EXPECT_EQ(state.cursor, 0);
  keys("25l");
  EXPECT_EQ(state.cursor, 25);
  // The stats panel's real-vs-blob numbers are computed on the move; no gaze network: no estimate.
  EXPECT_TRUE(std::isfinite(state.drive()->results[25].kl_blob));
  EXPECT_GT(state.drive()->results[25].cc_blob, 0.0f);
  EXPECT_TRUE(std::isnan(state.drive()->results[25].kl_est));
  EXPECT_NE(screen().find("centre blob"), std::string::npos);
  keys("L");
  EXPECT_EQ(state.cursor, 35);
  keys("L");
  EXPECT_EQ(state.cursor, 39);
  keys("g");
  EXPECT_EQ(state.cursor, 0);
  keys("G");
  EXPECT_EQ(state.cursor, 39);
  ctl->on_key(KEY_PPAGE);  // 1 s = 10 frames at 10 fps
  EXPECT_EQ(state.cursor, 29);
  keys(":12\n");
  EXPECT_EQ(state.cursor, 12);
  keys(":t 2.55\n");
  EXPECT_EQ(state.cursor, 25);
  keys(":t abc\n");
  EXPECT_TRUE(state.message_is_error);
  EXPECT_EQ(state.cursor, 25);
}

double steady_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

TEST_F(ControllerTest, GazeStatsFillInTheBackgroundAsWhenVisited) {
  EXPECT_TRUE(ctl->gaze_stats_pending());
  EXPECT_EQ(ctl->next_tick_in(steady_now()), 0.0);        // the event loop keeps going while frames remain
  EXPECT_FALSE(ctl->fill_gaze_stats(steady_now(), 0.0));  // no time, no work
  EXPECT_TRUE(std::isnan(state.drive()->results[39].kl_blob));
  // While the user types, the fill waits: a key never queues behind a slice.
  keys("l");
  const double typed = steady_now();
  EXPECT_FALSE(ctl->fill_gaze_stats(typed, 1.0));
  EXPECT_GT(ctl->next_tick_in(typed), 0.1);
  EXPECT_LE(ctl->next_tick_in(typed), app::Controller::kIdleBeforeFill);
  int slices = 0;
  while (ctl->fill_gaze_stats(typed + 1.0, 0.05)) ++slices;
  EXPECT_GE(slices, 1);
  EXPECT_FALSE(ctl->gaze_stats_pending());
  EXPECT_EQ(ctl->next_tick_in(typed + 1.0), 1.0);
  std::vector<float> kl, cc;
  int known = 0;
  for (const auto& r : state.drive()->results) {
    known += std::isfinite(r.kl_blob);
    kl.push_back(r.kl_blob);
    cc.push_back(r.cc_blob);
  }
  EXPECT_GE(known, 38);  // every frame with tracker samples in its window
  // Visiting a frame computes the same numbers again.
  for (long f : {5L, 17L, 39L}) {
    state.drive()->results[static_cast<std::size_t>(f)].kl_blob = NAN;
    keys(":" + std::to_string(f) + "\n");
    EXPECT_EQ(state.drive()->results[static_cast<std::size_t>(f)].kl_blob, kl[static_cast<std::size_t>(f)]) << f;
    EXPECT_EQ(state.drive()->results[static_cast<std::size_t>(f)].cc_blob, cc[static_cast<std::size_t>(f)]) << f;
  }
  EXPECT_NE(kl[5], kl[17]);  // per-frame values, not one number copied
}

TEST_F(ControllerTest, MarkCommitSaveWritesTheSegment) {
  keys("25li5lo");  // overtake 25..30
  EXPECT_EQ(state.drive()->unsaved_edits, 1);
  keys(":w\n");
  auto j = saved();
  ASSERT_EQ(j["segments"].size(), 2u);
  EXPECT_EQ(j["segments"][1]["start"], 25);
  EXPECT_EQ(j["segments"][1]["end"], 31);
  EXPECT_EQ(state.drive()->unsaved_edits, 0);
  EXPECT_NE(state.message.find("saved 1 drive"), std::string::npos);
}

TEST_F(ControllerTest, CommitBackwardsFromTheMarkAndMergeWithOverlap) {
  keys("22li");
  keys("6ho");  // from 16 to 22: overlaps the button's 10..19
  EXPECT_EQ(state.drive()->segments, (Segments{{SegmentKind::overtake, 10, 23}}));
  EXPECT_FALSE(state.pending_mark);
}

TEST_F(ControllerTest, DeleteToggleMoveUndoRedo) {
  keys("12lx");  // delete 10..19
  EXPECT_TRUE(state.drive()->segments.empty());
  keys("u");
  EXPECT_EQ(state.drive()->segments.size(), 1u);
  keys("k");  // now exclude
  EXPECT_EQ(state.drive()->segments[0].kind, SegmentKind::exclude);
  keys("3hI");  // cursor 9 is outside; I moves the next segment's start back to 9
  EXPECT_EQ(state.drive()->segments[0].start, 9);
  keys("15lO");  // cursor 24: O extends the previous segment's end to 24
  EXPECT_EQ(state.drive()->segments[0].end, 25);
  keys("uu");
  EXPECT_EQ(state.drive()->segments[0], (Segment{SegmentKind::exclude, 10, 20}));
  ctl->on_key(18);  // Ctrl-r
  EXPECT_EQ(state.drive()->segments[0].start, 9);
  keys(":w\n");
  EXPECT_EQ(saved()["segments"][0]["kind"], "exclude");
  EXPECT_EQ(saved()["segments"][0]["start"], 9);
}

TEST_F(ControllerTest, ExcludeInsideAnOvertakeIsCutOutAsOneUndoableEdit) {
  const Segments whole = {{SegmentKind::overtake, 10, 20}};
  keys("12li3l");  // the pending start at 12, the cursor at 15, inside the overtake 10..19
  keys("o");       // an overtake there changes nothing
  EXPECT_EQ(state.drive()->segments, whole);
  EXPECT_TRUE(state.message_is_error);
  keys("X");
  const Segments cut = {
      {SegmentKind::overtake, 10, 12}, {SegmentKind::exclude, 12, 16}, {SegmentKind::overtake, 16, 20}};
  EXPECT_EQ(state.drive()->segments, cut);
  EXPECT_NE(state.message.find("exclude 12-15 added, cut out of overtake 10-19"), std::string::npos) << state.message;
  EXPECT_FALSE(state.pending_mark);
  EXPECT_EQ(state.drive()->unsaved_edits, 1);
  keys("u");
  EXPECT_EQ(state.drive()->segments, whole);  // one undo gives the overtake back whole
  EXPECT_EQ(state.drive()->unsaved_edits, 0);
  ctl->on_key(18);  // Ctrl-r
  EXPECT_EQ(state.drive()->segments, cut);
  keys("X");  // no pending start
  EXPECT_TRUE(state.message_is_error);
  keys(":w\n");
  auto j = saved()["segments"];
  ASSERT_EQ(j.size(), 3u) << j.dump();
  EXPECT_EQ(j[1], (nlohmann::json{{"kind", "exclude"}, {"start", 12}, {"end", 16}}));
  EXPECT_EQ(j[2], (nlohmann::json{{"kind", "overtake"}, {"start", 16}, {"end", 20}}));
}

TEST_F(ControllerTest, SplitAtTheCursorByKeyAndCommand) {
  keys("10ls");  // the first frame of 10..19: nothing to split
  EXPECT_TRUE(state.message_is_error);
  EXPECT_EQ(state.drive()->segments.size(), 1u);
  keys("4ls");
  EXPECT_EQ(state.drive()->segments, (Segments{{SegmentKind::overtake, 10, 14}, {SegmentKind::overtake, 14, 20}}));
  EXPECT_NE(state.message.find("split: 10-13 and 14-19"), std::string::npos) << state.message;
  keys("3l:split\n");
  EXPECT_EQ(
      state.drive()->segments,
      (Segments{{SegmentKind::overtake, 10, 14}, {SegmentKind::overtake, 14, 17}, {SegmentKind::overtake, 17, 20}}));
  keys("k");  // the part under the cursor alone becomes an exclude
  EXPECT_EQ(state.drive()->segments[2], (Segment{SegmentKind::exclude, 17, 20}));
  keys("uuu");
  EXPECT_EQ(state.drive()->segments, (Segments{{SegmentKind::overtake, 10, 20}}));
  keys("30l:split\n");  // frame 37: no segment
  EXPECT_TRUE(state.message_is_error);
}

TEST_F(ControllerTest, TheUnsavedCounterCountsNetEdits) {
  keys("25li1lo");
  keys("4li1lo");
  keys("4li1lo");  // overtakes 25-26, 30-31 and 35-36
  EXPECT_EQ(state.drive()->unsaved_edits, 3);
  keys("uuu");
  EXPECT_EQ(state.drive()->unsaved_edits, 0);
  for (int i = 0; i < 3; ++i) ctl->on_key(18);  // Ctrl-r
  EXPECT_EQ(state.drive()->unsaved_edits, 3);   // not 9
  EXPECT_NE(screen().find("3 unsaved"), std::string::npos) << screen();
}

TEST_F(ControllerTest, JournalReplayedAtOpenIsAnnounced) {
  EXPECT_EQ(session->recovery_message(), "");
  keys("25li1lo4li1lo");
  ctl.reset();
  session.reset();  // quit without saving
  open({tmp / "T1_01"});
  EXPECT_EQ(session->recovery_message(), "T1_01: 2 edits recovered from labels.journal (:w saves them)");
  keys("uu:w\n");  // undone back to the overtake button's labels: nothing comes back next time
  ctl.reset();
  session.reset();
  open({tmp / "T1_01"});
  EXPECT_EQ(session->recovery_message(), "");
}

TEST_F(ControllerTest, CountsOnEveryMotion) {
  keys("25G");
  EXPECT_EQ(state.cursor, 25);  // frame 25, not the last
  keys("1G");
  EXPECT_EQ(state.cursor, 1);
  keys("G");
  EXPECT_EQ(state.cursor, 39);
  keys("7g");
  EXPECT_EQ(state.cursor, 7);
  keys("g");
  EXPECT_EQ(state.cursor, 0);
  keys("99G");
  EXPECT_EQ(state.cursor, 39);
  EXPECT_TRUE(state.message_is_error);
  // Segments starting at 10 (the button's), 25 and 30.
  keys("25Gi26Go30Gi31GXg");
  ASSERT_EQ(state.drive()->segments.size(), 3u);
  keys("2]");
  EXPECT_EQ(state.cursor, 25);
  keys("g3]");
  EXPECT_EQ(state.cursor, 30);
  keys("g9]");  // only three: the last of them
  EXPECT_EQ(state.cursor, 30);
  EXPECT_NE(state.message.find("only 3 segments after"), std::string::npos) << state.message;
  keys("G2[");
  EXPECT_EQ(state.cursor, 25);
  keys("]");
  EXPECT_EQ(state.cursor, 30);
  // Flagged frames 5, 21 and 33.
  for (long f = 0; f < 40; ++f)
    state.drive()->results[static_cast<std::size_t>(f)].mc_var = f == 5 || f == 21 || f == 33 ? 3.f : 0.1f;
  keys(":set flag=var>1\ng");
  keys("3f");
  EXPECT_EQ(state.cursor, 33);
  keys("2F");
  EXPECT_EQ(state.cursor, 5);
  keys("4f");  // 21, 33, then around: 5, 21
  EXPECT_EQ(state.cursor, 21);
  keys("f");
  EXPECT_EQ(state.cursor, 33);
}

TEST_F(ControllerTest, EditsAreInTheJournalBeforeSaving) {
  keys("30li2lo");
  ctl.reset();
  session.reset();  // like a crash: nothing saved
  Problems p;
  Drive d = Drive::open(tmp / "T1_01", p);
  LabelStore s = LabelStore::open_read_only(d, p);
  EXPECT_EQ(s.segments().size(), 2u);
  EXPECT_EQ(s.unsaved_edits(), 1);
}

TEST_F(ControllerTest, QuitAsksOnlyWithUnsavedEdits) {
  keys("q");
  EXPECT_TRUE(ctl->quit());
  ctl.reset();
  session.reset();
  SetUp();
  keys("5lx");  // nothing under the cursor: no edit
  EXPECT_TRUE(state.message_is_error);
  keys("12lxq");
  EXPECT_FALSE(ctl->quit());
  EXPECT_EQ(state.mode, ui::Mode::confirm_quit);
  EXPECT_NE(screen().find("1 unsaved edits in 1 drive."), std::string::npos);
  EXPECT_NE(screen().find(" QUIT? "), std::string::npos);  // the status bar says which mode the keys are in
  ctl->on_key(27);
  EXPECT_EQ(state.mode, ui::Mode::normal);
  keys("qy");
  EXPECT_TRUE(ctl->quit());
  EXPECT_TRUE(saved()["segments"].empty());
}

TEST_F(ControllerTest, SecondEditorOpensReadOnlyAndSaysWhy) {
  // The drive is locked by this test's first session; a second one must not edit it.
  Problems p;
  auto second = app::ReviewSession::open({tmp / "T1_01"}, p, {false});
  ui::AppState st;
  app::Controller c2(second, st, ui::Keymap::defaults());
  EXPECT_FALSE(st.drive()->editable);
  EXPECT_NE(st.message.find("being edited by another gazedrop"), std::string::npos) << st.message;
  c2.on_key('x');
  c2.on_key('1');
  c2.on_key('2');
  c2.on_key('l');
  c2.on_key('x');
  EXPECT_NE(st.message.find("read-only"), std::string::npos) << st.message;
  EXPECT_EQ(st.drive()->segments.size(), 1u);
}

TEST_F(ControllerTest, SeveralDrivesTabAndSaveAll) {
  fixture::FixtureOptions o;
  o.track = "T3";
  o.overtake = {};
  fixture::write_fixture_drive(tmp / "ds" / "T3_01", o);
  fixture::write_fixture_drive(tmp / "ds" / "T1_02");
  ctl.reset();
  session.reset();
  open({tmp / "ds"});
  ASSERT_EQ(state.drives.size(), 2u);
  EXPECT_EQ(state.drive()->name, "T1_02");  // sorted by folder name
  keys("12lx\t");
  EXPECT_EQ(state.drive()->name, "T3_01");
  EXPECT_EQ(state.cursor, 0);
  keys("i3lo:w\n");
  EXPECT_NE(state.message.find("saved 2 drives"), std::string::npos) << state.message;
  // Each drive keeps its position.
  ctl->on_key('\t');
  EXPECT_EQ(state.drive()->name, "T1_02");
  EXPECT_EQ(state.cursor, 12);
  keys("5l");
  ctl->on_key(KEY_BTAB);
  EXPECT_EQ(state.drive()->name, "T3_01");
  EXPECT_EQ(state.cursor, 3);
  keys("2\t");  // a count of two drives: around to this one
  EXPECT_EQ(state.drive()->name, "T3_01");
  EXPECT_EQ(state.cursor, 3);
  ctl->on_key('\t');
  EXPECT_EQ(state.cursor, 17);
  EXPECT_TRUE(fs::exists(tmp / "ds" / "T3_01" / "labels.json"));
  EXPECT_NE(screen().find("Drives (2)"), std::string::npos);
}

TEST_F(ControllerTest, CommandLineEditingAndHistory) {
  keys(":5");
  EXPECT_EQ(state.mode, ui::Mode::command);
  ctl->on_key(KEY_BACKSPACE);
  keys("7\n");
  EXPECT_EQ(state.cursor, 7);
  keys(":");
  ctl->on_key(KEY_UP);
  EXPECT_EQ(state.command_line, "7");
  ctl->on_key(27);
  EXPECT_EQ(state.mode, ui::Mode::normal);
  keys(":bogus\n");
  EXPECT_TRUE(state.message_is_error);
  keys(":set export_dir=/tmp/x\n");
  EXPECT_EQ(state.export_dir, "/tmp/x");
}

TEST_F(ControllerTest, PlaybackAdvancesAtTheDrivesRateAndStopsAtTheEnd) {
  keys(" ");
  EXPECT_TRUE(state.playing);
  ctl->on_tick(100.0);
  ctl->on_tick(100.35);  // 0.35 s at 10 fps
  EXPECT_EQ(state.cursor, 3);
  keys("+");
  ctl->on_tick(100.5);  // 0.2 s since the last step, now at 20 fps
  EXPECT_EQ(state.cursor, 7);
  ctl->on_tick(110.0);
  EXPECT_EQ(state.cursor, 39);
  EXPECT_FALSE(state.playing);
}

TEST_F(ControllerTest, MouseClickOnTheTimelineSeeks) {
  ui::ScreenLayout l = ui::layout_screen(120, 40, state);
  app::MouseEvent e{app::MouseEvent::Kind::click, l.timeline.x + l.timeline.w - 1, l.timeline.y + 2};
  ctl->on_mouse(e, 120, 40);
  EXPECT_EQ(state.cursor, 39);
  ctl->on_mouse({app::MouseEvent::Kind::wheel_up, 0, 0}, 120, 40);
  EXPECT_EQ(state.cursor, 38);
}

TEST_F(ControllerTest, ExportOfTheFrameAndTheSegmentRunInTheBackground) {
  keys(":set export_dir=" + (tmp / "exp").string() + "\n");
  keys("12le");  // frame 12, inside the button's overtake segment 10..19
  for (int i = 0; i < 200 && state.message.find("wrote") == std::string::npos; ++i) {
    ctl->poll_jobs();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_NE(state.message.find("T1_01_f000012_overlay.png"), std::string::npos) << state.message;
  EXPECT_TRUE(fs::exists(tmp / "exp" / "T1_01_f000012_overlay.png"));
  keys("E");
  for (int i = 0; i < 500 && state.message.find("wrote 11 files") == std::string::npos; ++i) {
    ctl->poll_jobs();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_NE(state.message.find("wrote 11 files"), std::string::npos) << state.message;  // 10 overlays + the timeline
  EXPECT_TRUE(fs::exists(tmp / "exp" / "T1_01_f000010-000019_timeline.png"));
  keys("GE");  // frame 39: no segment there
  EXPECT_TRUE(state.message_is_error);
}

TEST_F(ControllerTest, FlaggedFramesWorstListAndCompletion) {
  for (long f = 0; f < 40; ++f)
    state.drive()->results[static_cast<std::size_t>(f)].mc_var = f == 33 ? 5.f : f == 21 ? 4.f : 0.1f;
  keys(":set flag=var>1\n");
  keys("f");
  EXPECT_EQ(state.cursor, 21);
  keys("f");
  EXPECT_EQ(state.cursor, 33);
  keys("F");
  EXPECT_EQ(state.cursor, 21);
  keys(":worst 2\n");
  ASSERT_EQ(state.mode, ui::Mode::list);
  EXPECT_EQ(state.list.frames, (std::vector<long>{33, 21}));
  EXPECT_NE(screen().find("frame 33  var 5.0000"), std::string::npos) << screen();
  keys("j\n");
  EXPECT_EQ(state.mode, ui::Mode::normal);
  EXPECT_EQ(state.cursor, 21);
  keys(":set flag=speed>1\n");
  EXPECT_TRUE(state.message_is_error);
  keys(":mo");
  ctl->on_key('\t');
  EXPECT_EQ(state.command_line, "model ");  // accept, reject, revert
  keys("rev");
  ctl->on_key('\t');
  EXPECT_EQ(state.command_line, "model revert");
  ctl->on_key(27);
  keys(":ret");
  ctl->on_key('\t');
  EXPECT_EQ(state.command_line, "retrain");
  ctl->on_key(27);
  keys(":retrain\n");  // this drive has no dataset around it
  EXPECT_TRUE(state.message_is_error);
  EXPECT_NE(state.message.find("needs a dataset"), std::string::npos) << state.message;
}

TEST_F(ControllerTest, FlagJumpsCountAndSayWhenTheyWrap) {
  for (long f = 0; f < 40; ++f)
    state.drive()->results[static_cast<std::size_t>(f)].mc_var = f == 5 || f == 21 || f == 33 ? 4.f : 0.1f;
  keys(":set flag=var>1\n");
  keys("10gf");
  EXPECT_EQ(state.cursor, 21);
  EXPECT_EQ(state.message.rfind("flag 2/3 by var>1: var 4.0000", 0), 0u) << state.message;
  EXPECT_EQ(state.message.find("wrapped"), std::string::npos) << state.message;
  keys("2f");  // 33, then round the end to 5
  EXPECT_EQ(state.cursor, 5);
  EXPECT_EQ(state.message.rfind("flag 1/3", 0), 0u) << state.message;
  EXPECT_NE(state.message.find("(wrapped to the start)"), std::string::npos) << state.message;
  keys("F");
  EXPECT_EQ(state.cursor, 33);
  EXPECT_NE(state.message.find("flag 3/3"), std::string::npos) << state.message;
  EXPECT_NE(state.message.find("(wrapped to the end)"), std::string::npos) << state.message;
  // The next key clears the message.
  keys("l");
  EXPECT_EQ(state.message, "");
}

TEST_F(ControllerTest, ZoomStopsWhereTheWindowStopsNarrowing) {
  // 40 frames: 40 -> 20 -> 10 -> 5 (below 8 frames it stops): 3 steps.
  const int deepest = ui::max_zoom(40);
  EXPECT_EQ(deepest, 3);
  keys("20g");
  for (int i = 0; i < 10; ++i) keys("z");
  EXPECT_EQ(state.zoom, deepest);
  EXPECT_NE(state.message.find("zoomed in as far as it goes"), std::string::npos) << state.message;
  EXPECT_NE(screen().find("(zoom 8x)"), std::string::npos) << screen();
  const ui::TimelineWindow w = ui::timeline_window(state);
  EXPECT_EQ(w.last - w.first + 1, 5);
  keys("ZZZ");  // as many presses back out as in
  EXPECT_EQ(state.zoom, 0);
  EXPECT_NE(screen().find("(whole drive)"), std::string::npos);
}

TEST_F(ControllerTest, At80x24TheGazeStatsAndTheSegmentStayVisible) {
  keys("15g");  // inside the fixture's overtake 10-19
  const std::string s = screen(80, 24);
  EXPECT_NE(s.find("Gaze vs real"), std::string::npos) << s;
  EXPECT_NE(s.find("centre blob"), std::string::npos) << s;
  EXPECT_NE(s.find("segment       overtake 10-19"), std::string::npos) << s;
  EXPECT_NE(s.find("MC variance"), std::string::npos) << s;
}

TEST_F(ControllerTest, TooSmallTerminalSaysSo) {
  std::string s = screen(60, 20);
  EXPECT_NE(s.find("terminal too small"), std::string::npos);
  EXPECT_NE(s.find("60x20, need at least 80x24"), std::string::npos);
}

TEST_F(ControllerTest, HelpIsGeneratedFromTheActionTable) {
  keys("?");
  std::string s = screen(120, 50);
  for (const auto& a : ui::action_table()) EXPECT_NE(s.find(a.help), std::string::npos) << a.help;
  EXPECT_NE(s.find("Ctrl-r"), std::string::npos);
  ctl->on_key(27);
  EXPECT_EQ(state.mode, ui::Mode::normal);
}

// A dataset that names a gaze model (no cache): the stats panel gets real-vs-estimated KL/CC computed by
// the model, and a driving model of the estimated variant predicts in the background from the same maps.
TEST(ControllerEstimatedGaze, DatasetGazeModelFeedsTheStatsAndThePredictor) {
  test::TempDir tmp;
  const fs::path ds = tmp / "ds";
  fixture::write_fixture_drive(ds / "T1_01");
  {
    nn::ThreadPool pool(1);
    nn::GazeNetConfig c;
    c.width = 64;
    c.height = 32;
    c.widths = {4, 4, 4, 4, 4};
    nn::GazeGenerator g(pool, c, 3);
    nn::GazeModelInfo info;
    info.config = c;
    info.input = nn::gaze_input_spec(c);
    fs::create_directories(ds / "models");
    nn::save_gaze_model(ds / "models" / "gaze.gdm", info, g);
  }
  test::write_text(ds / "dataset.json",
                   R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"gaze_model":"models/gaze.gdm"})");
  auto t = test::run(std::string(GAZEDROP_BIN) + " train " + test::shell_quote(ds.string()) +
                     " --variant estimated --epochs 1 --batch 16 --out " +
                     test::shell_quote((ds / "models" / "m.gdm").string()));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  test::write_text(
      ds / "dataset.json",
      R"({"format":"gazedrop-dataset/1","seen":["T1"],"unseen":[],"model":"models/m.gdm","gaze_model":"models/gaze.gdm"})");
  Problems p;
  app::ReviewSession session = app::ReviewSession::open({ds}, p, {false});
  ui::AppState state;
  app::Controller ctl(session, state, ui::Keymap::defaults());
  ASSERT_TRUE(session.model_path());
  ASSERT_TRUE(ctl.load_model(session.model_path())) << state.message;  // as review_main does
  for (char c : std::string("25l")) ctl.on_key(c);
  ASSERT_EQ(state.cursor, 25);
  const ui::FrameResult& r = state.drive()->results[25];
  EXPECT_TRUE(std::isfinite(r.kl_est));
  EXPECT_TRUE(std::isfinite(r.cc_est));
  for (int i = 0; i < 500 && std::isnan(state.drive()->results[25].predicted); ++i) {
    ctl.poll_jobs();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(std::isfinite(state.drive()->results[25].predicted)) << state.message;
  std::error_code ec;  // the TUI never caches estimates (only `gaze estimate` does)
  for (const auto& e : fs::directory_iterator(ds / "T1_01" / ".gazedrop", ec))
    EXPECT_EQ(e.path().filename().string().rfind("estimated-gaze-", 0), std::string::npos) << e.path();
}

}  // namespace
