// `import dreyeve RUN_DIR --out DRIVE`: one DR(eye)VE run (speed_course_coord.txt, etg_samples.txt,
// and video_garmin.avi / video_saliency.avi when present) into a drive, one frame per row of the
// roof camera's 25 fps (docs/importers.md):
// - with video_garmin.avi: a video drive of the roof camera's frames, whose gaze is the run's
//   projected fixation maps, video_saliency.avi, imported as gaze_maps/ (the raw X, Y of
//   etg_samples.txt are in the glasses' video and cannot be placed in these frames);
// - without it: a drive without frames whose frame is the glasses' view (960x720), with the raw gaze
//   of etg_samples.txt aligned by frame_gar.
// DR(eye)VE records no steering angle: the steering is derived from the course (GPS heading) as the
// road-wheel angle of a bicycle model, atan(wheelbase * yaw rate / speed), the yaw rate taken over
// +-0.5 s; the drive's import block says so.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/import/import_report.hpp"

namespace gd {

struct DreyeveDriveOptions {
  std::filesystem::path run_dir, out;
  double wheelbase_m = 2.8;  // an Audi A4's (DR(eye)VE's car) is 2.82 m
  std::string track = "dreyeve";
  bool force = false;
};

ImportReport import_dreyeve_drive(const DreyeveDriveOptions& o, const std::function<void(long, long)>& progress = {});

// The road-wheel angle (deg, positive right) from headings (deg from north, clockwise) and speeds
// (m/s) at `fps`: atan(wheelbase * dpsi/dt / v), dpsi/dt from the headings `half` frames either side
// (unwrapped across north); 0 where v < 2 m/s (the heading of a car standing still means nothing).
std::vector<double> steering_from_course(const std::vector<double>& course_deg, const std::vector<double>& speed_ms,
                                         double fps, double wheelbase_m, int half);

}  // namespace gd
