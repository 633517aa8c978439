// A Tobii-style I-VT fixation filter for gaze samples in image coordinates, the detector that
// tools/gaze_events.py implements too (docs/simulator.md, "The gaze model"): a 3-sample moving
// median of the gaze angles, sample-to-sample angular velocity, fixations = runs of valid samples
// below the velocity threshold lasting at least the minimum duration (span + one sample period).
// No gap filling, no merging. Used to check that simulated gaze fixates like real gaze.
#pragma once
#include <vector>

#include "core/drive/drive.hpp"

namespace gd {

struct IvtSettings {
  double hfov_deg = 60;           // the pinhole camera the normalised x, y belong to
  int width = 320, height = 160;  // its image size (only the aspect and focal matter)
  double velocity_deg_s = 30;
  double min_fixation_s = 0.060;
};

struct Fixation {
  double start = 0, duration = 0;  // s
};

struct FixationSummary {
  long fixations = 0;
  double median_s = 0;       // median fixation duration
  double per_second = 0;     // fixations per second of recording
  double invalid_share = 0;  // share of samples that are invalid
  // The spread of the valid samples' angles (deg; y positive = down): sd, and the 5%, 50% and
  // 95% points of the vertical.
  double x_sd_deg = 0, y_sd_deg = 0;
  double y_p05_deg = 0, y_p50_deg = 0, y_p95_deg = 0;
};

std::vector<Fixation> detect_fixations(const std::vector<GazeSample>& samples, const IvtSettings& s = {});
FixationSummary summarise_fixations(const std::vector<GazeSample>& samples, const IvtSettings& s = {});

}  // namespace gd
