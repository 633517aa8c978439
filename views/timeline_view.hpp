// The timeline: human vs predicted steering (braille line plot), MC variance and KL sparklines,
// overtake and exclude segments as coloured bars, the cursor and a pending mark; the whole drive
// or a zoomed window around the cursor.
#pragma once
#include <optional>

#include "views/app_state.hpp"
#include "views/canvas.hpp"

namespace gd::ui {

constexpr int kTimelineHeight = 9;
constexpr int kTimelineMargin = 6;  // left column of row labels

struct TimelineWindow {
  long first = 0, last = 0;  // frames shown, inclusive
};
TimelineWindow timeline_window(const AppState& s);
// The deepest zoom that still narrows the window of a drive of `frames` frames: each step halves it,
// down to kMinZoomSpan frames.
constexpr long kMinZoomSpan = 8;
int max_zoom(long frames);

void draw_timeline(Canvas& c, Rect r, const AppState& s);
// The frame under column x of a timeline drawn in r (mouse seeks); nullopt outside the plot.
std::optional<long> timeline_frame_at(Rect r, const AppState& s, int x);

}  // namespace gd::ui
