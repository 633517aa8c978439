// The frame view: the current frame in Unicode half blocks (two pixel rows per cell) in 256
// colours, the real gaze as a heat tint, the estimated gaze as an outline, and the gaze trail; an
// ASCII luminance ramp without colours or UTF-8.
#pragma once
#include "views/app_state.hpp"
#include "views/canvas.hpp"

namespace gd::ui {

void draw_frame_view(Canvas& c, Rect r, const AppState& s);
// The image area inside r for an image of w x h pixels (aspect kept; half blocks when unicode).
Rect frame_image_rect(Rect r, int image_w, int image_h, bool half_blocks);

}  // namespace gd::ui
