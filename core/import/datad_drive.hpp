// `import datad FILE --out DRIVE`: a DATAD feature CSV (a driver in a CARLA simulator at ~70 Hz)
// into a drive without frames ("frames": "none"): one frame row per data row, steering from the
// simulator's steer in [-1,1] times --steering-scale, speed from main_car_speed(km/h), and the gaze
// from ScreenPoint2D on the surround screen (--frame-size). The review TUI, `info`, the timeline and
// the CSV export work on it; the commands that need images say so (docs/importers.md).
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/import/gaze_import.hpp"
#include "core/import/import_report.hpp"

namespace gd {

struct DatadDriveOptions {
  std::filesystem::path file, out;
  std::optional<FrameSize> frame_size;  // the surround screen in pixels (required)
  // Road-wheel degrees per unit of CARLA's steer: its default vehicle turns its wheels up to 70 deg.
  double steering_scale_deg = 70;
  std::string track = "datad";
  bool force = false;
};

ImportReport import_datad_drive(const DatadDriveOptions& o);

}  // namespace gd
