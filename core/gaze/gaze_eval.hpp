// The paper's Table 1 over a dataset (`gazedrop gaze eval`): per track, KL and CC against the real gaze
// map for the centre blob and for the estimated maps, with seen and unseen averages. Read-only.
// Every average is a mean over frames: a track's over its compared frames, seen/unseen over all compared
// frames of their tracks (so longer drives weigh more). Frames without gaze are skipped and counted.
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/dataset.hpp"
#include "core/gaze/frame_gaze_stats.hpp"
#include "core/util/problem.hpp"

namespace gd {

struct MeanKlCc {
  long frames = 0;        // frames compared
  long cc_undefined = 0;  // of which CC was reported as 0 because a map was constant
  double kl_sum = 0, cc_sum = 0;
  void add(const KlCc& v);
  void add(const MeanKlCc& other);
  std::optional<double> kl() const;  // mean over frames; none when no frame was compared
  std::optional<double> cc() const;
};

struct GazeEvalGroup {
  long drives = 0;
  long frames = 0;               // all frames of the drives
  long frames_with_gaze = 0;     // compared against the blob
  long frames_without_gaze = 0;  // skipped: no recorded map and no valid sample in the window
  long frames_unreadable = 0;    // skipped: the recorded gaze map or the cached estimate could not be read
  MeanKlCc blob, estimated;
  void add(const GazeEvalGroup& other);
};

struct GazeEvalTrack {
  std::string name;
  TrackSplit split = TrackSplit::seen;
  GazeEvalGroup result;
};

struct GazeEvalResult {
  std::vector<GazeEvalTrack> tracks;  // seen tracks, then unseen, each sorted by name
  GazeEvalGroup seen, unseen;
  std::vector<std::string> estimated_notes;  // distinct descriptions of where estimates came from (or why not)
  long drives_failed = 0;                    // drives that could not be opened (their problems are below)
  Problems problems{10};                     // drives refused, maps that could not be read
};

struct GazeEvalOptions {
  FrameGazeStatsSettings stats;                     // comparison size, real-map window and sigma, blob sigma
  std::optional<std::filesystem::path> gaze_model;  // passed to open_estimated_gaze()
};

// Called after each frame; `total` is the frame count of every drive that opened.
using GazeEvalProgress = std::function<void(long done, long total, const std::string& drive)>;

// `dataset` gives the split of each drive's track (null: every track is seen).
GazeEvalResult evaluate_gaze(const std::vector<std::filesystem::path>& drive_dirs, const Dataset* dataset,
                             const GazeEvalOptions& options, const GazeEvalProgress& progress = {});

}  // namespace gd
