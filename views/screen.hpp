// The whole screen: layout of the panels for a terminal size, and drawing every panel from the
// state. The layout is a pure function so the app can map mouse clicks to panels.
#pragma once
#include "views/actions.hpp"
#include "views/app_state.hpp"
#include "views/canvas.hpp"

namespace gd::ui {

constexpr int kMinWidth = 80, kMinHeight = 24;
constexpr int kStatsRows = 18;

struct ScreenLayout {
  bool too_small = false;
  Rect title, frame, stats, drives, jobs, retrain, timeline, status, hint;
};

ScreenLayout layout_screen(int width, int height, const AppState& s);
void draw_screen(Canvas& c, const AppState& s, const Keymap& keys);

}  // namespace gd::ui
