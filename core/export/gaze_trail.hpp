// The gaze trail of the frame overlay: each sample of the window a white dot, fainter and smaller
// with age, the newest one ringed. Its cost is bounded whatever the drive holds: samples that land on
// the same dot at nearly the same age are blended in one step (the pixels drawn one by one, to two
// gray levels but for a few antialiased edge pixels), and a window denser than any tracker records
// is thinned evenly.
#pragma once
#include <cstddef>
#include <opencv2/core.hpp>
#include <vector>

#include "core/gaze/gaze_map.hpp"

namespace gd {

// At most this many samples per frame are drawn: 8 kHz (above any tracker's rate) over a 0.5 s window.
inline constexpr std::size_t max_trail_samples = 4000;

// Draws `trail` (oldest first, positions in [0,1]) onto the 8-bit BGR image, ages measured back from t
// over window seconds; a dot's radius is in units of scale.
void draw_gaze_trail(cv::Mat& img, const std::vector<GazePoint>& trail, double t, double window, int scale);

}  // namespace gd
