// `import udacity`: a Udacity behavioural-cloning driving_log.csv (the simulator's recording, or the
// CarND sample with its header) into a new drive folder through DriveWriter.
//   rows:     center,left,right,steering,throttle,brake,speed; header optional; "," or ", " between fields
//   images:   relative to the log's folder, or absolute; a foreign (e.g. Windows) absolute path that does
//             not exist here falls back to <logdir>/IMG/<basename>; only the chosen camera is needed;
//             hard-linked (else copied) into frames/, all of one size and kind (read from their headers)
//   steering: s in [-1,1] * scale (default 25) = road-wheel degrees; the simulator's positive steering
//             is to the right, as in gazedrop, so the sign is kept
//   speed:    mph * 0.44704 = m/s
//   time:     from the image names (center_2016_12_01_13_30_48_287.jpg), t = 0 at the first frame; when
//             a name has no timestamp or the times do not increase, t = row / fallback_fps (reported)
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/import/import_report.hpp"

namespace gd {

struct UdacityOptions {
  std::filesystem::path log, out;
  std::string camera = "center";  // center | left | right
  double steering_scale_deg = 25;
  bool skip_missing = false;  // drop rows whose image is missing or unreadable instead of refusing
  bool force = false;         // replace the drive in a non-empty --out folder
  double fallback_fps = 10;   // frame rate when the names carry no usable timestamps
  std::string track = "udacity";
  // > 0: one drive per continuous stretch, split where consecutive frames are more than this many
  // seconds apart: <out>-1, <out>-2, ... (docs/importers.md).
  double split_gaps_s = 0;
};

// Frame steps longer than this many median steps are reported as gaps in the recording.
inline constexpr double kGapInMedianSteps = 5;

// Throws InputError (every problem, file:line: field) when the log is refused; nothing is written then.
ImportReport import_udacity(const UdacityOptions& o);

// The time in milliseconds since 1970 (the local time read as if it were UTC) that a Udacity image
// name carries: "center_2016_12_01_13_30_48_287.jpg" -> 1480599048287; nullopt when it has none.
// Integer milliseconds, so that differences are exact (a double of seconds since 1970 is not).
std::optional<long long> udacity_name_time_ms(const std::string& file_name);

// A path as the log gives it, resolved: relative to `log_dir`, or absolute; a path that does not
// exist (e.g. "C:\Users\me\IMG\center_...jpg") falls back to <log_dir>/IMG/<basename>. `fell_back`
// says whether the fallback was used.
std::filesystem::path resolve_udacity_path(const std::string& as_written, const std::filesystem::path& log_dir,
                                           bool& fell_back);

}  // namespace gd
