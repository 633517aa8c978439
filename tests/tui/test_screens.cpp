// Golden screens: each panel drawn on the text canvas from a fixed state and compared with a file
// in tests/data/tui/. After a deliberate change, regenerate with GAZEDROP_UPDATE_GOLDEN=1 and
// read the diff before committing it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "tests/support/temp_dir.hpp"
#include "views/frame_view.hpp"
#include "views/palette.hpp"
#include "views/panels.hpp"
#include "views/screen.hpp"
#include "views/text_canvas.hpp"
#include "views/timeline_view.hpp"

using namespace gd;
using namespace gd::ui;

namespace {

AppState sample_state() {
  AppState s;
  DriveState d;
  d.name = "T1_01";
  d.track = "T1";
  d.split = "seen";
  d.frames = 200;
  d.fps = 10;
  d.width = 64;
  d.height = 32;
  d.model_name = "real.gdm";
  for (int i = 0; i < 200; ++i) {
    d.t.push_back(i / 10.0);
    d.steering.push_back(static_cast<float>(8 * std::sin(i * 0.05)));
    FrameResult r;
    if (i < 150) {
      r.predicted = d.steering.back() + static_cast<float>(std::sin(i * 0.7));
      r.network = i >= 50 && i < 80 ? 1 : 0;
      r.mc_mean = r.predicted + 0.1f;
      r.mc_var = static_cast<float>(0.5 + 0.5 * std::cos(i * 0.1));
      r.mc_T = 50;
      r.drop_rate = 0.42f;
      r.kl_est = static_cast<float>(1.0 + 0.5 * std::sin(i * 0.2));
      r.cc_est = 0.55f;
      r.kl_blob = 2.1f;
      r.cc_blob = 0.2f;
    }
    d.results.push_back(r);
  }
  d.segments = {{SegmentKind::overtake, 50, 80}, {SegmentKind::exclude, 120, 130}};
  d.unsaved_edits = 2;
  DriveState e = d;
  e.name = "T3_01";
  e.track = "T3";
  e.split = "unseen";
  e.unsaved_edits = 0;
  s.drives = {d, e};
  s.cursor = 60;
  s.pending_mark = 40;
  s.message = "overtake 50-79 added";
  cv::Mat img(32, 64, CV_8UC1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) img.at<uchar>(y, x) = static_cast<uchar>(y < 12 ? 180 : 40 + 2 * x);
  s.frame.image = img;
  s.frame.real_gaze = gaze_map_from_points({{0.5f, 0.4f, 0.0}}, 64, 32, 0.05);
  s.frame.trail = {{0.45f, 0.4f, 5.5}, {0.5f, 0.4f, 5.9}, {0.52f, 0.41f, 6.0}};
  s.jobs = {{"MC T=50", 0.4, "frame 80/200", true, false}};
  return s;
}

// The sample with a second model B compared: B predicts a smoother curve, 2 deg below A at frame
// 60, with its own variance; its MC is still running at the cursor's frame in the B-computing test.
AppState compared_state() {
  AppState s = sample_state();
  s.compare_model = "uniform.gdm";
  for (DriveState& d : s.drives)
    for (std::size_t i = 0; i < 120; ++i) {
      FrameResult& r = d.results[i];
      r.b = {d.steering[i] - 2.f, r.network, d.steering[i] - 1.9f, 0.2f, 50, 0.3f};
    }
  return s;
}

// The colour of cell (x, y)'s upper pixel of the sample frame drawn without any overlay.
std::int16_t c_gray_of(AppState s, int x, int y) {
  s.overlays = {false, false, false, 1.0};
  TextCanvas c(64, 17);
  draw_frame_view(c, {0, 0, 64, 17}, s);
  return c.style_at(x, y).fg;
}

void check_golden(const std::string& name, const std::string& got) {
  std::filesystem::path path = std::filesystem::path(GAZEDROP_TESTDATA) / "tui" / (name + ".txt");
  if (std::getenv("GAZEDROP_UPDATE_GOLDEN")) {
    std::ofstream(path) << got << "\n";
    return;
  }
  std::string want = test::read_text(path);
  if (!want.empty() && want.back() == '\n') want.pop_back();
  EXPECT_EQ(got, want) << "golden screen " << path << " differs; regenerate with GAZEDROP_UPDATE_GOLDEN=1 if intended";
}

std::string draw(int w, int h, const std::function<void(Canvas&)>& f, bool unicode = true, int colors = 256) {
  TextCanvas c(w, h, unicode, colors);
  f(c);
  return c.str();
}

TEST(GoldenScreens, StatsPanel) {
  AppState s = sample_state();
  check_golden("stats", draw(38, 20, [&](Canvas& c) { draw_stats_panel(c, {0, 0, 38, 20}, s); }));
}

TEST(GoldenScreens, StatsPanelWithoutPredictions) {
  AppState s = sample_state();
  s.cursor = 170;
  s.pending_mark.reset();
  check_golden("stats_na", draw(38, 20, [&](Canvas& c) { draw_stats_panel(c, {0, 0, 38, 20}, s); }));
}

TEST(GoldenScreens, StatsPanelComparingTwoModels) {
  AppState s = compared_state();
  const std::string got = draw(38, 20, [&](Canvas& c) { draw_stats_panel(c, {0, 0, 38, 20}, s); });
  check_golden("stats_compare", got);
  // The same 18 rows as one model: the segment under the cursor still shows.
  EXPECT_NE(got.find("segment       overtake 50-79"), std::string::npos) << got;
  // A - B at frame 60: (steering + sin(0.7 * 60)) - (steering - 2) = 2 + sin(42) = 1.0835.
  EXPECT_NE(got.find("A - B         +1.08"), std::string::npos) << got;
}

TEST(GoldenScreens, TimelineComparingTwoModels) {
  AppState s = compared_state();
  TextCanvas c(100, 11);
  draw_timeline(c, {0, 0, 100, 11}, s);
  check_golden("timeline_compare", c.str());
  EXPECT_EQ(c.row(6).substr(0, 5), "var A");
  EXPECT_EQ(c.row(7).substr(0, 5), "var B");
  // B's line (blue) is drawn where B alone has dots, A's (vermillion) where A alone has them (A
  // follows the human line closely: most of its cells are shared, white).
  auto count = [](const TextCanvas& t, int rows, std::int16_t colour) {
    int n = 0;
    for (int y = 1; y <= rows; ++y)
      for (int x = kTimelineMargin; x < 100; ++x) n += t.style_at(x, y).fg == colour;
    return n;
  };
  EXPECT_GT(count(c, 5, palette::blue), 10);
  EXPECT_GT(count(c, 5, palette::vermillion), 0);
  // Without B: no blue line, and the variance row is A's alone.
  s.compare_model.clear();
  TextCanvas one(100, 11);
  draw_timeline(one, {0, 0, 100, 11}, s);
  EXPECT_EQ(count(one, 6, palette::blue), 0);
  EXPECT_EQ(one.row(7).substr(0, 3), "var");
  EXPECT_EQ(one.row(8).substr(0, 2), "KL");
}

TEST(GoldenScreens, Timeline) {
  AppState s = sample_state();
  check_golden("timeline", draw(100, 10, [&](Canvas& c) { draw_timeline(c, {0, 0, 100, 10}, s); }));
  s.zoom = 2;
  check_golden("timeline_zoom", draw(100, 10, [&](Canvas& c) { draw_timeline(c, {0, 0, 100, 10}, s); }));
}

TEST(GoldenScreens, TheCursorMarkNeverHidesATickLabel) {
  AppState s = sample_state();
  s.pending_mark.reset();
  s.cursor = -1;  // outside the window: no mark
  TextCanvas ref(100, 10);
  draw_timeline(ref, {0, 0, 100, 10}, s);
  int on_labels = 0;
  for (long f = 0; f < 200; ++f) {
    s.cursor = f;
    TextCanvas c(100, 10);
    draw_timeline(c, {0, 0, 100, 10}, s);
    for (int x = kTimelineMargin; x < 100; ++x) {
      const char32_t want = ref.at(x, 9), got = c.at(x, 9);
      if (want != U' ') {
        EXPECT_EQ(got, want) << "frame " << f << ", column " << x << ": the cursor hid the axis";
        if (c.style_at(x, 9).bg == palette::yellow) ++on_labels;  // the cursor's cell, highlighted
      } else {
        EXPECT_TRUE(got == U' ' || got == U'▲') << "frame " << f << ", column " << x;
      }
    }
  }
  EXPECT_GT(on_labels, 10);  // the cursor crossed the labels and was shown on them
}

TEST(GoldenScreens, TimelineAscii) {
  AppState s = sample_state();
  check_golden("timeline_ascii", draw(
                                     100, 10,
                                     [&](Canvas& c) {
                                       draw_timeline(c, {0, 0, 100, 10}, s);
                                     },
                                     false, 0));
}

TEST(GoldenScreens, DriveListAndJobs) {
  AppState s = sample_state();
  check_golden("drives", draw(36, 4, [&](Canvas& c) { draw_drive_list(c, {0, 0, 36, 4}, s); }));
  check_golden("jobs", draw(36, 3, [&](Canvas& c) { draw_jobs_panel(c, {0, 0, 36, 3}, s); }));
}

TEST(GoldenScreens, StatusAndHint) {
  AppState s = sample_state();
  Keymap k = Keymap::defaults();
  check_golden("status", draw(100, 2, [&](Canvas& c) {
                 draw_status_bar(c, {0, 0, 100, 1}, s);
                 draw_hint_line(c, {0, 1, 100, 1}, k);
               }));
  s.mode = Mode::command;
  s.command_line = "t 12.5";
  check_golden("status_command", draw(40, 1, [&](Canvas& c) { draw_status_bar(c, {0, 0, 40, 1}, s); }));
}

TEST(GoldenScreens, HelpOverlay) {
  AppState s = sample_state();
  s.mode = Mode::help;
  Keymap k = Keymap::defaults();
  check_golden("help", draw(100, 45, [&](Canvas& c) { draw_help_overlay(c, {0, 0, 100, 45}, s, k); }));
}

TEST(GoldenScreens, AsciiFrameView) {
  AppState s = sample_state();
  check_golden("frame_ascii", draw(
                                  40, 12,
                                  [&](Canvas& c) {
                                    draw_frame_view(c, {0, 0, 40, 12}, s);
                                  },
                                  false, 0));
}

TEST(GoldenScreens, HalfBlockFrameViewColours) {
  // Colours are not in the text: check the cells directly. Two pixel rows per cell; the sky
  // (gray 180) is on top, the tint of the gaze at (0.5, 0.4) is warm, the newest trail point white.
  AppState s = sample_state();
  TextCanvas c(64, 17);
  draw_frame_view(c, {0, 0, 64, 17}, s);
  Rect img = frame_image_rect({0, 0, 64, 16}, 64, 32, true);
  EXPECT_EQ(img.w, 64);
  EXPECT_EQ(img.h, 16);
  EXPECT_EQ(c.at(2, 1), U'▀');
  EXPECT_EQ(c.style_at(2, 1).fg, palette::xterm_gray(180));
  Style gaze = c.style_at(34, 7);  // off the trail, inside the gaze
  int r = (gaze.fg - 16) / 36, b = (gaze.fg - 16) % 6;
  EXPECT_GT(gaze.fg, 15);
  EXPECT_LT(gaze.fg, 232);
  EXPECT_GT(r, b) << "the gaze tint should be warm, found xterm colour " << gaze.fg;
  EXPECT_EQ(c.row(16).substr(0, 3), "█");  // the legend under the image
}

TEST(GoldenScreens, OverlaysTurnOffAndFade) {
  AppState s = sample_state();
  auto cell = [&](const Overlays& o) {
    s.overlays = o;
    TextCanvas c(64, 17);
    draw_frame_view(c, {0, 0, 64, 17}, s);
    return std::pair{c.style_at(34, 7).fg, c.row(16)};
  };
  const auto [full, legend] = cell({});
  const auto [off, legend_off] = cell({false, true, true, 1.0});
  const auto [faint, legend_faint] = cell({true, true, true, 0.25});
  // The pixel under the gaze: tinted with the heat map, its plain gray without it, between at 25%.
  EXPECT_NE(full, off);
  EXPECT_EQ(off, c_gray_of(s, 34, 7));
  EXPECT_NE(faint, full);
  EXPECT_NE(faint, off);
  EXPECT_EQ(legend.find("off"), std::string::npos) << legend;
  EXPECT_NE(legend_off.find("real gaze: off"), std::string::npos) << legend_off;
  EXPECT_NE(legend_faint.find("real gaze 25%"), std::string::npos) << legend_faint;
  const auto [no_trail, legend_no_trail] = cell({true, true, false, 1.0});
  EXPECT_NE(legend_no_trail.find("gaze trail: off"), std::string::npos) << legend_no_trail;
}

TEST(GoldenScreens, ASyntheticPairingIsNamedUnderTheFrame) {
  AppState s = sample_state();
  s.drives[0].synthetic_gaze = true;
  TextCanvas c(64, 17);
  draw_frame_view(c, {0, 0, 64, 17}, s);
  EXPECT_NE(c.row(16).find("real gaze (synthetic)"), std::string::npos) << c.row(16);
}

TEST(GoldenScreens, WholeScreen) {
  AppState s = sample_state();
  Keymap k = Keymap::defaults();
  check_golden("screen_120x40", draw(120, 40, [&](Canvas& c) { draw_screen(c, s, k); }));
}

// The retrain panel at 80 and 100 columns (a 33-column panel): the ETA is whole, and the follow and
// overtake networks have their own loss and MAE rows, each with its last value.
TEST(Screens, RetrainPanelKeepsTheEtaAndAPairOfRowsPerNetwork) {
  AppState s = sample_state();
  RetrainView& v = s.retrain;
  v.visible = true;
  v.phase = "training";
  v.out = "retrained-1.gdm";
  v.network = "overtake";
  v.epoch = 2;
  v.epochs = 3;
  v.step = 140;
  v.steps = 250;
  v.loss = 0.0123;
  v.eta_s = 3725;  // 1:02:05
  v.fraction = 0.71;
  v.series = {{"follow", {0.9f, 0.5f, 0.3f}, {1.4f, 1.1f, 0.987f}}, {"overtake", {2.0f}, {2.5f}}};
  for (int w : {80, 100}) {
    const std::string screen = draw(w, 50, [&](Canvas& c) { draw_screen(c, s, Keymap::defaults()); });
    EXPECT_NE(screen.find("71% ETA 1:02:05"), std::string::npos) << w << " columns:\n" << screen;
    EXPECT_NE(screen.find("overtake epoch 2/3 step 140/250"), std::string::npos) << screen;
    std::vector<std::string> rows;
    for (std::size_t at = 0; at < screen.size();) {
      const auto nl = screen.find('\n', at);
      rows.push_back(screen.substr(at, nl - at));
      at = nl == std::string::npos ? screen.size() : nl + 1;
    }
    auto row_with = [&](const std::string& a, const std::string& b) {
      for (std::size_t i = 0; i < rows.size(); ++i)
        if (rows[i].find(a) != std::string::npos && rows[i].find(b) != std::string::npos) return static_cast<int>(i);
      return -1;
    };
    const int follow = row_with("follow", "loss"), overtake = row_with("overtake", "loss");
    ASSERT_GE(follow, 0) << screen;
    ASSERT_GE(overtake, 0) << screen;
    EXPECT_NE(rows[static_cast<std::size_t>(follow)].find("0.3000"), std::string::npos) << screen;
    EXPECT_NE(rows[static_cast<std::size_t>(follow) + 1].find("MAE"), std::string::npos) << screen;
    EXPECT_NE(rows[static_cast<std::size_t>(follow) + 1].find("0.9870"), std::string::npos) << screen;
    EXPECT_NE(rows[static_cast<std::size_t>(overtake)].find("2.0000"), std::string::npos) << screen;
    EXPECT_NE(rows[static_cast<std::size_t>(overtake) + 1].find("2.5000"), std::string::npos) << screen;
  }
}

// The quit prompt names each running job with what quitting does to it, and offers cancel-and-quit
// or back.
TEST(Screens, QuitPromptSaysWhatQuittingDoesToEachJob) {
  AppState s = sample_state();
  s.mode = Mode::confirm_quit;
  s.quit_jobs = {{"an export (12/147 files)", "stops it before its next frame; the files it wrote stay"},
                 {"retraining retrained-1.gdm", "stops it; its partial model file is deleted"}};
  for (int w : {80, 120}) {
    const std::string screen = draw(w, 40, [&](Canvas& c) { draw_screen(c, s, Keymap::defaults()); });
    for (const char* want :
         {"Running: an export (12/147 files)", "quitting stops it before its next frame; the files it wrote stay",
          "Running: retraining retrained-1.gdm", "quitting stops it; its partial model file is deleted",
          "y  save, cancel the jobs and quit", "n  cancel the jobs, quit without saving",
          "Esc  go back (the jobs go on)"})
      EXPECT_NE(screen.find(want), std::string::npos) << w << " columns: " << want << "\n" << screen;
  }
  for (auto& d : s.drives) d.unsaved_edits = 0;
  const std::string screen = draw(80, 30, [&](Canvas& c) { draw_screen(c, s, Keymap::defaults()); });
  EXPECT_NE(screen.find("y  cancel the jobs and quit"), std::string::npos) << screen;
}

}  // namespace
