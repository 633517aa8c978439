// What an importer did, as data: rows read, rows rejected and samples made invalid (by reason, with
// counts and the first line numbers), the rate found, the time overlap with the drive and the
// conversions applied. The app prints it as text or, with --json, as JSON.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace gd {

struct ReasonCount {
  std::string reason;  // "confidence below 0.6"
  long count = 0;
  std::vector<long> first_lines;  // the first few 1-based line numbers of the input
};

// Counts rows per reason in the order the reasons first appear; keeps the first few lines of each.
class ReasonTally {
 public:
  static constexpr std::size_t kLinesKept = 5;
  void add(const std::string& reason, long line);
  const std::vector<ReasonCount>& items() const { return items_; }
  long total() const;
  long count(const std::string& reason) const;  // 0 when the reason never occurred

 private:
  std::vector<ReasonCount> items_;
};

// Times in the drive's seconds, after alignment.
struct TimeOverlap {
  double gaze_start = 0, gaze_end = 0;    // first and last sample
  double drive_start = 0, drive_end = 0;  // first and last frame
  double overlap_s = 0;                   // length of [gaze_start, gaze_end] n [drive_start, drive_end]
  double drive_fraction = 0;              // overlap_s / drive duration (1 for a one-frame drive it covers)
  long frames_covered = 0;                // frames with a valid sample in the window before them
  long frame_count = 0;
  double window_s = 0.5;
};

// How a table of signals was resampled to the frames (import video).
struct ResampleCounts {
  long matched = 0, interpolated = 0, held = 0;  // frames: a row within 1 ms, between two rows, not covered
  long rows_unused = 0;                          // per-frame tables: rows after the last frame
  double max_gap_s = 0;                          // the longest step between the rows around a frame
};

struct ImportReport {
  std::string importer;                     // "udacity", "pupil", "tobii", "tobii-tsv", "dreyeve", "datad"
  std::string input;                        // the file as the user named it
  std::string drive;                        // the drive folder written or edited
  long rows_read = 0;                       // data rows of the input (header and metadata lines not counted)
  ReasonTally rejected;                     // rows not imported at all, by reason
  ReasonTally invalid;                      // gaze rows imported with valid = 0, by reason
  long written = 0;                         // frames (udacity) or gaze samples written
  long frames_written = 0;                  // importers that write frames and gaze samples: the frames
  long valid = 0;                           // gaze samples written with valid = 1
  double rate_hz = 0;                       // samples (frames) per second over the input's span, in its own clock
  double median_interval_s = 0;             // median of the positive time steps, in the input's clock
  double drive_rate_hz = 0;                 // the rate in the drive's time (rate_hz / R); what drive.json records
  std::optional<TimeOverlap> overlap;       // gaze imports only
  std::optional<ResampleCounts> resampled;  // import video with a signals table
  std::string alignment;                    // gaze imports: the formula used, with its numbers
  std::string pairing;                      // gaze imports: "recorded" | "synthetic"
  std::vector<std::string> conversions;     // units, axes, times: one sentence each
  std::vector<std::string> notes;           // things the user should read: fallbacks, skipped files, warnings
};

nlohmann::json to_json(const ReasonTally& t);
nlohmann::json to_json(const ImportReport& r);

}  // namespace gd
