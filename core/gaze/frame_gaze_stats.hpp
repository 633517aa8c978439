// Per-frame gaze statistics for the app (TUI stats panel, timeline, exports, `gaze eval`): KL and CC of
// the real gaze map against the estimated map and against the centre blob, for one frame, cheaply enough
// to run on every cursor move (bench/bench_saliency.cpp measures it). Metrics as saliency_metrics.hpp.
#pragma once
#include <list>
#include <opencv2/core.hpp>
#include <optional>

#include "core/drive/drive.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/gaze_map.hpp"
#include "core/gaze/saliency_metrics.hpp"

namespace gd {

struct KlCc {
  double kl = 0, cc = 0;
  bool cc_undefined = false;  // a map was constant (or empty): cc is reported as 0
};

struct FrameGazeStats {
  bool has_real = false;             // the frame has a real map (a recorded map, or valid samples in the window)
  bool real_recorded = false;        // from gaze_maps/ rather than gaze.csv
  int real_points = 0;               // samples in the window (0 for recorded maps)
  std::optional<KlCc> vs_estimated;  // none without a real map or without an estimated map
  std::optional<KlCc> vs_blob;       // none without a real map
};

struct FrameGazeStatsSettings {
  int width = 128, height = 64;  // comparison resolution, W x H: the gaze network's output size
  GazeMapSettings real;          // window and sigma of the real map
  double blob_sigma_frac = 0.1;  // the centre blob, as center_blob()
};

// Holds the buffers and the blob cache, so a call allocates nothing large once warm. Not thread safe:
// one calculator per thread.
class FrameGazeStatsCalculator {
 public:
  explicit FrameGazeStatsCalculator(FrameGazeStatsSettings settings = {});
  const FrameGazeStatsSettings& settings() const { return settings_; }

  // One frame of a drive: its real map at the settings' size, and the estimated map from `estimated`
  // (null: none). Throws InputError when the frame's recorded gaze map or cached estimate cannot be read.
  FrameGazeStats frame(const Drive& drive, long frame, EstimatedGazeSource* estimated = nullptr);

  // From maps: `real` (empty Mat = the frame has no gaze) at its own size; `estimated` (null or empty =
  // none) is resized to it. Throws InputError for a refused map (NaN, negative, several channels).
  FrameGazeStats compare(const cv::Mat& real, const cv::Mat* estimated);

  // The centre blob prepared at `size`, computed once per size (the 4 most recent sizes are kept).
  const SaliencyMap& blob(cv::Size size);

 private:
  struct CachedBlob {
    cv::Size size;
    SaliencyMap map;
  };
  FrameGazeStatsSettings settings_;
  SaliencyMap real_, estimated_;
  std::list<CachedBlob> blobs_;  // most recently used first; list nodes keep references stable
};

}  // namespace gd
