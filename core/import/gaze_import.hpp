// `import gaze`: attaches an eye tracker's samples to an existing drive. The format readers (one file
// each) turn a file into samples in its own clock, with x, y in [0,1] of the frame, origin top-left;
// the shared steps here check the time order, align the samples to the drive
//   time:  t_drive = (t_gaze - t_gaze_first) * R + S
//   index: t_drive = the time of drive frame (index - index_first), samples of one index spread
//          evenly up to the next frame, + S
//   clock: t_drive = the gaze file's wall clock - the drive's (both carried by the files), + S
// measure the rate and the overlap, and write gaze.csv and drive.json under the drive's lock.
#pragma once
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/import/clock.hpp"
#include "core/import/import_report.hpp"
#include "core/import/text_table.hpp"

namespace gd {

enum class GazeFormat { pupil, tobii, tobii_tsv, dreyeve, datad };
const char* to_string(GazeFormat f);
std::optional<GazeFormat> parse_gaze_format(std::string_view s);

enum class GazeAlign { time, index, clock };

// A fixation from a fixation export covers its whole duration: its point is repeated every this many
// seconds or less (evenly, start and end included), so that every frame during a long fixation has
// the gaze in its window (Tobii TSV and CSV fixation files, Pupil fixations.csv).
inline constexpr double fixation_sample_step_s = 0.02;

struct GazeReadOptions {
  double min_confidence = 0.6;          // Pupil: samples below are kept with valid = 0
  std::optional<FrameSize> frame_size;  // pixel formats: the size that maps pixels to [0,1]
};

// One data row of a tracker file after its format's rules.
struct RawGazeSample {
  double t = 0;            // seconds in the file's own clock
  long index = -1;         // the file's frame index (Pupil world_index, DR(eye)VE frame_gar); -1 when none
  float x = NAN, y = NAN;  // [0,1] of the frame, origin top-left; NaN when invalid
  bool valid = false;
  long line = 0;  // 1-based line in the file
};

struct RawGaze {
  std::vector<RawGazeSample> samples;  // in file order
  std::string device;                  // for drive.json gaze.device
  std::string time_column;             // for messages: "gaze_timestamp"
  std::string index_column;            // the column --align index uses; empty when the format has none
  std::optional<Clock> clock;          // the wall clock the file carries: its reading = t + clock->t0_s
};

// The readers fill report.rows_read, .rejected, .invalid and .conversions, and throw InputError with
// every problem found (file:line: field: expected ..., found ...) when the file is refused.
RawGaze read_pupil_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report);
// Pupil Player's fixations.csv (start_timestamp, duration ms, norm_pos_x/_y, confidence): each
// fixation at its point over its whole duration; and its blinks.csv, whose blinks make the samples
// within them invalid (read_pupil_gaze applies a blinks.csv beside gaze_positions.csv).
RawGaze read_pupil_fixations(const std::string& path, const GazeReadOptions& o, ImportReport& report);
void apply_pupil_blinks(RawGaze& raw, const std::string& blinks_path, ImportReport& report);
// A Pupil norm_pos (origin bottom-left) and confidence into the sample (x, y top-left; valid or
// not), counting each reason that makes it invalid.
void set_pupil_point(double x, double y, double confidence, double min_confidence, const std::string& below,
                     RawGazeSample& s, ImportReport& report);
RawGaze read_tobii_csv_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report);
// A Tobii fixation file (EMDAT's label,x,y,start,end,duration), which `--format tobii` reads too.
bool is_tobii_fixation_header(std::string_view first_line);
RawGaze read_tobii_fixation_csv(const std::string& path, ImportReport& report);
RawGaze read_tobii_tsv_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report);
RawGaze read_dreyeve_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report);
RawGaze read_datad_gaze(const std::string& path, const GazeReadOptions& o, ImportReport& report);
RawGaze read_gaze_file(GazeFormat format, const std::string& path, const GazeReadOptions& o, ImportReport& report);

// Refuses a file whose times decrease (every such line, capped) or that holds no sample.
void check_gaze_times(const RawGaze& raw, const std::string& path);

// Samples per second over the file's span and the median positive step, in the file's clock.
void measure_rate(const std::vector<RawGazeSample>& samples, double& rate_hz, double& median_interval_s);

struct GazeAlignment {
  GazeAlign align = GazeAlign::time;
  double offset_s = 0;  // S
  double rate = 1;      // R (time alignment only)
  // Clock alignment: t_drive = t_gaze + gaze clock t0 - drive clock t0 (+ the zone when one clock is
  // UTC and the other local: local = UTC + zone_offset_s) + S.
  std::optional<Clock> drive_clock;
  std::optional<double> zone_offset_s;
};

// The samples in the drive's time. `description` receives the formula with its numbers.
// Throws InputError when index alignment is asked of a file without an index or its index decreases.
std::vector<GazeSample> align_gaze(const RawGaze& raw, const std::vector<FrameRow>& frames, double fps,
                                   const GazeAlignment& a, const std::string& path, std::string& description);

// The aligned samples' span against the drive's, and how many frames have a valid sample in the
// `window_s` before them (as the real gaze map needs).
TimeOverlap time_overlap(const std::vector<GazeSample>& samples, const std::vector<FrameRow>& frames,
                         double window_s = 0.5);

struct GazeImportOptions {
  GazeFormat format = GazeFormat::pupil;
  std::filesystem::path file, drive;
  GazeAlignment alignment;
  GazeReadOptions read;
  bool synthetic = false;  // gaze and frames from different recordings: "pairing": "synthetic"
  bool force = false;      // replace an existing gaze.csv
};

// Reads, aligns and writes. Takes the drive's lock for the whole edit (refused while the TUI holds it),
// writes gaze.csv and then drive.json atomically, and keeps every other key of drive.json.
ImportReport import_gaze(const GazeImportOptions& o);

}  // namespace gd
