// The small panels around the frame: stats, drive list, jobs, title, status bar, hint line, and
// the help overlay (generated from the action and command tables and the keymap).
#pragma once
#include "views/actions.hpp"
#include "views/app_state.hpp"
#include "views/canvas.hpp"

namespace gd::ui {

void draw_title_bar(Canvas& c, Rect r, const AppState& s);
void draw_stats_panel(Canvas& c, Rect r, const AppState& s);
void draw_drive_list(Canvas& c, Rect r, const AppState& s);
void draw_jobs_panel(Canvas& c, Rect r, const AppState& s);
void draw_status_bar(Canvas& c, Rect r, const AppState& s);
void draw_hint_line(Canvas& c, Rect r, const Keymap& keys);
void draw_help_overlay(Canvas& c, Rect r, const AppState& s, const Keymap& keys);
void draw_quit_prompt(Canvas& c, Rect r, const AppState& s);
void draw_retrain_panel(Canvas& c, Rect r, const AppState& s);
void draw_list_overlay(Canvas& c, Rect r, const AppState& s);
constexpr int kRetrainRows = 10;

// Lines of the help overlay (for tests and scrolling).
std::vector<std::string> help_lines(const Keymap& keys);

}  // namespace gd::ui
