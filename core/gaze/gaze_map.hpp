// Real gaze maps from raw tracker samples, recorded gaze-map PNGs, and the centre Gaussian blob.
// Maps are CV_32F and sum to 1 (a distribution over pixels); an empty Mat means "no gaze".
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "core/drive/drive.hpp"

namespace gd {

struct GazeMapSettings {
  double window_s = 0.5;     // valid samples with t in [t_frame - window, t_frame]
  double sigma_frac = 0.05;  // Gaussian sigma as a fraction of the map width
};

struct GazePoint {
  float x = 0, y = 0;  // [0,1] of the frame, origin top-left
  double t = 0;
};

// Valid samples in the window ending at time t (samples sorted by time).
std::vector<GazePoint> gaze_points_in_window(const std::vector<GazeSample>& samples, double t, double window_s);

// Sum of one Gaussian per point, normalised to sum 1; empty when there are no points.
cv::Mat gaze_map_from_points(const std::vector<GazePoint>& points, int width, int height, double sigma_frac);

// A Gaussian centred on the map, normalised to sum 1 (the paper's "centre blob" baseline and the
// fallback of the real variant for frames without gaze).
cv::Mat center_blob(int width, int height, double sigma_frac = 0.1);

// Reads a recorded gaze map (a PNG of at most kMaxGazeMapSide per side, 8/16-bit, gray or colour,
// read as gray), resized to width x height (bilinear) and normalised to sum 1. Throws InputError
// naming the file when it is not such a PNG or cannot be decoded.
inline constexpr int kMaxGazeMapSide = 4096;
cv::Mat load_gaze_map_png(const std::filesystem::path& path, int width, int height);

struct RealGaze {
  cv::Mat map;            // empty when the frame has no gaze
  bool recorded = false;  // from gaze_maps/ rather than gaze.csv
  int points = 0;         // samples in the window (0 for recorded maps)
};

// The frame's real gaze map at width x height: the recorded map when present, else the samples.
RealGaze real_gaze_map(const Drive& drive, long frame, int width, int height, const GazeMapSettings& s = {});

}  // namespace gd
