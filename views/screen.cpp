#include "views/screen.hpp"

#include <algorithm>

#include "views/frame_view.hpp"
#include "views/palette.hpp"
#include "views/panels.hpp"
#include "views/timeline_view.hpp"

namespace gd::ui {

ScreenLayout layout_screen(int w, int h, const AppState& s) {
  ScreenLayout l;
  if (w < kMinWidth || h < kMinHeight) {
    l.too_small = true;
    return l;
  }
  l.title = {0, 0, w, 1};
  l.status = {0, h - 2, w, 1};
  l.hint = {0, h - 1, w, 1};
  const int side_w = std::clamp(w / 3, 34, 44);
  const DriveState* d = s.drive();
  const bool images = d && d->has_images;
  // The frame takes what its aspect needs (plus its legend row); the timeline gets the rest.
  // The right column needs the stats (18 rows), the drive list and the jobs.
  const int drives_need = s.drives.size() > 1 ? std::min<int>(static_cast<int>(s.drives.size()) + 1, 8) : 0;
  const int retrain_need = s.retrain.visible ? kRetrainRows : 0;
  const int side_need =
      kStatsRows + drives_need + retrain_need + (s.jobs.empty() ? 0 : 1 + 2 * static_cast<int>(s.jobs.size()));
  // A compared model B adds its variance row to the timeline.
  const int timeline_min = kTimelineHeight + (s.compare_model.empty() ? 0 : 1);
  int timeline_h = timeline_min;
  if (images && d->width > 0 && d->height > 0) {
    int avail = h - 3 - timeline_min;
    Rect img = frame_image_rect({0, 0, w - side_w - 1, avail - 1}, d->width, d->height, true);
    timeline_h = std::clamp(h - 3 - std::max(img.h + 1, side_need), timeline_min, timeline_min + 8);
  } else if (!images) {
    timeline_h = std::clamp((h - 3) / 2, timeline_min, timeline_min + 8);
  }
  l.timeline = {0, h - 2 - timeline_h, w, timeline_h};
  const int mid_top = 1, mid_h = l.timeline.y - mid_top;
  int side_x = images ? w - side_w : 0;
  int side_width = images ? side_w : w;
  if (images) l.frame = {0, mid_top, w - side_w - 1, mid_h};
  const int stats_h = std::min(mid_h, kStatsRows);
  l.stats = {side_x + 1, mid_top, side_width - 1, stats_h};
  int rest_y = mid_top + stats_h, rest_h = mid_h - stats_h;
  int retrain_h = std::min(rest_h, retrain_need);
  int jobs_h = s.jobs.empty() ? 0 : std::min(rest_h - retrain_h, 1 + 2 * static_cast<int>(s.jobs.size()));
  int drives_h = s.drives.size() > 1 ? rest_h - jobs_h - retrain_h : 0;
  l.drives = {side_x + 1, rest_y, side_width - 1, drives_h};
  l.jobs = {side_x + 1, rest_y + drives_h, side_width - 1, jobs_h};
  l.retrain = {side_x + 1, rest_y + drives_h + jobs_h, side_width - 1, retrain_h};
  if (!images && s.drives.size() > 1) {  // without a frame view, the drive list sits beside the stats
    l.stats.w = side_width / 2;
    l.drives = {side_width / 2 + 1, mid_top, side_width / 2 - 1, mid_h - jobs_h};
  }
  return l;
}

void draw_screen(Canvas& c, const AppState& s, const Keymap& keys) {
  ScreenLayout l = layout_screen(c.width(), c.height(), s);
  if (l.too_small) {
    std::string a = "terminal too small", b = std::to_string(c.width()) + "x" + std::to_string(c.height()) +
                                              ", need at least " + std::to_string(kMinWidth) + "x" +
                                              std::to_string(kMinHeight);
    c.text(std::max(0, (c.width() - display_width(a)) / 2), c.height() / 2 - 1, a, {palette::vermillion, -1, true});
    c.text(std::max(0, (c.width() - display_width(b)) / 2), c.height() / 2, b, {});
    c.text(std::max(0, (c.width() - 11) / 2), c.height() / 2 + 1, "q quits", {palette::mid_gray, -1});
    return;
  }
  draw_title_bar(c, l.title, s);
  if (s.drives.empty()) {
    c.text(2, 3, "no drives open", {});
  } else {
    if (!l.frame.empty())
      draw_frame_view(c, l.frame, s);
    else if (s.drive() && !s.drive()->has_images)
      c.text(l.stats.x, l.timeline.y - 1, "this drive has no images: timeline and stats only", {palette::mid_gray, -1});
    draw_stats_panel(c, l.stats, s);
    draw_drive_list(c, l.drives, s);
    draw_jobs_panel(c, l.jobs, s);
    draw_retrain_panel(c, l.retrain, s);
    draw_timeline(c, l.timeline, s);
  }
  draw_status_bar(c, l.status, s);
  draw_hint_line(c, l.hint, keys);
  Rect all{0, 0, c.width(), c.height()};
  if (s.mode == Mode::help) draw_help_overlay(c, all, s, keys);
  if (s.mode == Mode::confirm_quit) draw_quit_prompt(c, all, s);
  if (s.mode == Mode::list) draw_list_overlay(c, all, s);
}

}  // namespace gd::ui
