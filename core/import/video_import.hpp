// `import video VIDEO --out DRIVE`: a video (any container and codec OpenCV's FFmpeg backend reads)
// becomes a video drive, the file hard-linked (else copied) into it and indexed once; frame times
// are the video's presentation times (variable rates included) or i / --fps. An optional table of
// signals (steering, speed, overtake button), one row per frame or timestamped, is resampled to the
// frames: a row within 1 ms of a frame is matched, others interpolated linearly between the rows
// around the frame (the button: the last row's value), and frames the table does not cover (before
// its first row, after its last, or in a gap of more than 5 of its median steps) are held at the
// nearest row and labelled exclude, so that training skips them (docs/importers.md).
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/import/import_report.hpp"

namespace gd {

struct VideoImportOptions {
  std::filesystem::path video, out;
  std::optional<std::filesystem::path> signals;  // --steering CSV
  std::string steering_column = "steering";
  std::string steering_unit = "deg";          // deg | rad | norm:K (a value in [-1, 1] times K degrees)
  std::string time_column;                    // empty: one row per frame, in order
  std::string speed_column, overtake_column;  // empty: "speed" / "overtake_button" when the table has them
  std::string speed_unit = "m/s";             // m/s | km/h | mph
  double offset_s = 0;                        // the table's time + offset = the video's time
  std::optional<double> fps;                  // frame i at i / fps instead of the video's times
  std::string track = "video";
  bool force = false;
};

// The frames the table did not cover, as [start, end) ranges (labelled exclude in the drive).
struct VideoImportResult {
  ImportReport report;
  std::vector<std::pair<long, long>> uncovered;
};

VideoImportResult import_video(const VideoImportOptions& o, const std::function<void(long, long)>& progress = {});

// "deg" -> 1, "rad" -> 180/pi, "norm:25" -> 25: degrees per unit; nullopt when malformed.
std::optional<double> steering_unit_scale(const std::string& unit);

}  // namespace gd
