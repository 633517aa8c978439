// The numbers `gazedrop info` shows for a drive: size, steering range, gaze coverage, segments.
#pragma once
#include <nlohmann/json_fwd.hpp>
#include <string>

#include "core/drive/drive.hpp"
#include "core/labels/segments.hpp"

namespace gd {

struct DriveSummary {
  long frames = 0;
  double duration_s = 0, fps = 0;
  double steering_min = 0, steering_max = 0, steering_mean_abs = 0;
  double speed_min = 0, speed_max = 0;
  long recovery_frames = 0;
  long gaze_samples = 0, gaze_valid = 0;
  double gaze_rate_hz = 0;   // measured from the samples' times
  double gaze_coverage = 0;  // fraction of frames with a valid sample in the window before them
  long recorded_gaze_maps = 0;
  long overtake_segments = 0, overtake_frames = 0, exclude_segments = 0, exclude_frames = 0;
};

DriveSummary summarize(const Drive& drive, const Segments& segments, double gaze_window_s = 0.5);
nlohmann::json to_json(const DriveSummary& s);

}  // namespace gd
