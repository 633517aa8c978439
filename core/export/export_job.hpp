// What `gazedrop export` and the TUI's e/E do: gather a drive's frames, labels, predictions (from a
// model, through the prediction cache when it holds them) and gaze statistics, and write the
// overlays, timeline plots, MJPG videos and CSV tables named from the drive folder:
//   <drive>_f000010_overlay.png, <drive>_f000010-000012_timeline.png, <drive>_f000010-000012_overlay.avi,
//   <drive>_frames.csv, <drive>_annotations.csv.
// Existing files are refused (all of them listed) unless `force`; nothing is written into the drive.
#pragma once
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/export/overlay.hpp"
#include "core/export/timeline_plot.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/frame_gaze_stats.hpp"
#include "core/infer/predictor.hpp"
#include "core/labels/segments.hpp"

namespace gd {

// frames: the drive's own images as PNG (<name>_frames/NNNNNN.png), e.g. a video drive's decoded frames.
enum class ExportWhat { overlay, timeline, video, csv, frames };
std::optional<ExportWhat> export_what_from_string(const std::string& s);

struct FrameRange {
  long first = 0, last = 0;  // inclusive
  long size() const { return last - first + 1; }
};

// Everything a drive export needs; predictions may be unknown (drawn as "n/a").
struct DriveExportContext {
  const Drive* drive = nullptr;
  Segments segments;
  std::vector<FramePrediction> predictions;  // one per frame of the drive (unknown where not computed)
  EstimatedGazeSource* estimated = nullptr;
  std::string model_name;
  // A second model B compared with the first (A): its predictions, one per frame, and its file name;
  // compare_name "" = no comparison.
  std::vector<FramePrediction> compare_predictions;
  std::string compare_name;
  GazeMapSettings gaze;
  double steering_range = 0;  // overlay strip half width, deg; 0 = from the drive's steering (set by overlay_data)
  const std::atomic<bool>* cancel = nullptr;  // when set, the export stops before the next frame (ExportCancelled)
};

// Thrown by run_export (and timeline_data) when the context's cancel flag is set; the files written
// before stay, none is left half written.
struct ExportCancelled : std::runtime_error {
  ExportCancelled() : std::runtime_error("export cancelled") {}
};

// The overlay of one frame (real gaze at the frame's size, estimated map, trail, numbers).
OverlayData overlay_data(const DriveExportContext& c, long frame, FrameGazeStatsCalculator& stats);
// The timeline of a range; KL/CC per frame computed from the gaze maps.
TimelineData timeline_data(const DriveExportContext& c, FrameRange range, FrameGazeStatsCalculator& stats);

struct ExportPlan {
  std::vector<FrameRange> ranges;  // each gets its overlays / timeline / video
  std::set<ExportWhat> what;
  int scale = 3;
  std::filesystem::path out;
  bool force = false;
};

// The files a plan writes, in order (for the refusal message and the report).
std::vector<std::filesystem::path> planned_files(const DriveExportContext& c, const ExportPlan& p);
// Writes them; `progress(done, total)` per file. Throws InputError (existing files without force,
// unreadable frame) and IoError (cannot write).
std::vector<std::filesystem::path> run_export(const DriveExportContext& c, const ExportPlan& p,
                                              const std::function<void(long, long)>& progress = nullptr);

}  // namespace gd
