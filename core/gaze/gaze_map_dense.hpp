// The real gaze map of a window that holds many samples (a tracker that repeats one timestamp, a
// very high rate): the direct sum of one Gaussian per sample costs samples x width x height, so
// above gaze_map_direct_limit samples the map is built in O(samples + width x height x kernel).
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "core/gaze/gaze_map.hpp"

namespace gd {

// A window of a few hundred samples (seconds of a 60-1200 Hz tracker) still takes the direct sum.
inline constexpr std::size_t gaze_map_direct_limit = 512;

// Each sample's weight is split bilinearly between the four nearest pixel centres, and the grid is
// convolved with the same Gaussian (separable, cut at 5 sigma); normalised to sum 1. For samples on
// pixel centres this equals the direct sum up to the cut tails (< 4e-6 of the peak).
cv::Mat gaze_map_from_many_points(const std::vector<GazePoint>& points, int width, int height, double sigma_frac);

}  // namespace gd
