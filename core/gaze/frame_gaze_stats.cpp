#include "core/gaze/frame_gaze_stats.hpp"

namespace gd {

namespace {

KlCc kl_cc(const SaliencyMap& real, const SaliencyMap& other) {
  KlCc r;
  r.kl = *kl_divergence(real, other).value;
  MetricResult cc = correlation_coefficient(real, other);
  r.cc = *cc.value;
  r.cc_undefined = !cc.warnings.empty();
  return r;
}

}  // namespace

FrameGazeStatsCalculator::FrameGazeStatsCalculator(FrameGazeStatsSettings settings) : settings_(settings) {}

const SaliencyMap& FrameGazeStatsCalculator::blob(cv::Size size) {
  for (auto it = blobs_.begin(); it != blobs_.end(); ++it) {
    if (it->size != size) continue;
    blobs_.splice(blobs_.begin(), blobs_, it);
    return blobs_.front().map;
  }
  blobs_.push_front(
      {size, SaliencyMap(center_blob(size.width, size.height, settings_.blob_sigma_frac), "centre blob")});
  if (blobs_.size() > 4) blobs_.pop_back();
  return blobs_.front().map;
}

FrameGazeStats FrameGazeStatsCalculator::compare(const cv::Mat& real, const cv::Mat* estimated) {
  FrameGazeStats s;
  if (real.empty()) return s;
  s.has_real = true;
  real_.assign(real, "real map");
  s.vs_blob = kl_cc(real_, blob(real_.size()));
  if (estimated && !estimated->empty()) {
    estimated_.assign(*estimated, "estimated map", real_.size());
    s.vs_estimated = kl_cc(real_, estimated_);
  }
  return s;
}

FrameGazeStats FrameGazeStatsCalculator::frame(const Drive& drive, long frame, EstimatedGazeSource* estimated) {
  RealGaze g = real_gaze_map(drive, frame, settings_.width, settings_.height, settings_.real);
  std::optional<cv::Mat> est;
  if (!g.map.empty() && estimated && estimated->available()) est = estimated->map(frame);
  FrameGazeStats s = compare(g.map, est ? &*est : nullptr);
  s.real_recorded = g.recorded;
  s.real_points = g.points;
  return s;
}

}  // namespace gd
