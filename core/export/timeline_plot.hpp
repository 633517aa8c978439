// The timeline plot of a drive or a frame range: human and predicted steering with the MC +-1
// sigma band (of two models, A and B, when one is compared), MC variance, and KL / CC per frame, in three panels over
// time, with overtake and exclude segments shaded, axes with ticks and units, and a legend. NaN values are gaps.
#pragma once
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/labels/segments.hpp"

namespace gd {

struct TimelineData {
  std::string title;  // "T1_01 frames 10-250"
  long first_frame = 0;
  std::vector<double> t;                                          // s, one per frame of the range
  std::vector<double> human, predicted, mc_mean, mc_var, kl, cc;  // same length; NaN = not available
  Segments segments;                                              // in drive frame numbers
  bool synthetic_gaze = false;  // the "real" gaze of KL/CC was laid over these frames from another recording
  std::string steering_origin;  // how the degrees came from the recording (steering_origin()); "" = as recorded
  // A compared model B: its series (same length as t) and both models' names; model_b "" = none.
  std::string model_a, model_b;
  std::vector<double> predicted_b, mc_mean_b, mc_var_b;
  bool compared() const { return !model_b.empty(); }
};

cv::Mat render_timeline(const TimelineData& d, cv::Size size = {1400, 900});

// Tick values for an axis over [lo, hi]: about `count` "nice" steps (1, 2, 5 x 10^k).
std::vector<double> nice_ticks(double lo, double hi, int count = 6);

}  // namespace gd
