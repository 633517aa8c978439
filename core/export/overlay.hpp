// The frame overlay a reviewer puts in a report: the frame scaled up, the real gaze as a
// translucent heat map, the estimated gaze as contours, the gaze trail fading with age, a steering
// strip with the human and predicted angles and the MC +-1 sigma band (of two models, A and B, when
// one is compared), an OVERTAKE badge, a header with the numbers, and a legend. Anything not
// available reads "n/a".
#pragma once
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/gaze/gaze_map.hpp"

namespace gd {

struct OverlayData {
  std::string drive;  // folder name
  long frame = 0;
  double t = 0;
  cv::Mat image;                      // 8-bit gray or BGR; empty = "no image"
  cv::Mat real_gaze, estimated_gaze;  // maps over the whole frame, any size; empty = n/a
  bool synthetic_gaze = false;        // the drive's gaze was laid over its frames from another recording
  std::string steering_origin;        // how the degrees came from the recording (steering_origin()); "" = as recorded
  std::vector<GazePoint> trail;       // oldest first
  double window_s = 0.5;
  double human = NAN;                                   // deg
  double predicted = NAN, mc_mean = NAN, mc_var = NAN;  // deg, deg, deg^2
  int mc_T = 0;
  std::string network;        // "follow" / "overtake" / "" when unknown
  double kl = NAN, cc = NAN;  // real vs estimated
  double kl_blob = NAN, cc_blob = NAN;
  bool overtake = false, exclude = false;
  std::string model;  // model file name, "" = none
  // A compared model B (drawn beside A when model_b is not ""): its file name and numbers.
  std::string model_b;
  double predicted_b = NAN, mc_mean_b = NAN, mc_var_b = NAN;
  double steering_range = 0;  // half width of the steering strip, deg; 0 = from the values
};

struct OverlayOptions {
  int scale = 3;
};

// A strip half-width that holds +-max_abs with room to spare, on a round number (deg).
double steering_strip_range(double max_abs);

// A BGR image: header, the scaled frame with overlays, the steering strip, the legend.
cv::Mat render_overlay(const OverlayData& d, const OverlayOptions& o = {});

}  // namespace gd
