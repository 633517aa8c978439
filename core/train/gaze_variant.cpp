#include "core/train/gaze_variant.hpp"

#include <cmath>

namespace gd {

const char* to_string(GazeVariant v) {
  switch (v) {
    case GazeVariant::uniform: return "uniform";
    case GazeVariant::real: return "real";
    case GazeVariant::estimated: return "estimated";
    case GazeVariant::blob: return "blob";
  }
  return "?";
}

std::optional<GazeVariant> gaze_variant_from_string(const std::string& s) {
  for (GazeVariant v : {GazeVariant::uniform, GazeVariant::real, GazeVariant::estimated, GazeVariant::blob})
    if (s == to_string(v)) return v;
  return std::nullopt;
}

double default_dp(GazeVariant v) { return v == GazeVariant::uniform ? 0.1 : 0.7; }

static int work_height(int w, int h) { return std::max(1, static_cast<int>(std::lround(kGazeWorkWidth * static_cast<double>(h) / w))); }

GazeProvider::GazeProvider(GazeVariant variant, InputSpec spec, GazeMapSettings settings, EstimatedMapFn estimated)
    : variant_(variant), spec_(spec), settings_(settings), estimated_(std::move(estimated)) {}

FrameGaze GazeProvider::for_frame(const Drive& drive, long frame) const {
  const int wh = work_height(drive.meta().width, drive.meta().height);
  auto blob = [&] { return crop_map(center_blob(kGazeWorkWidth, wh), spec_); };
  FrameGaze g;
  switch (variant_) {
    case GazeVariant::uniform: return g;
    case GazeVariant::blob: g.map = blob(); return g;
    case GazeVariant::real: {
      RealGaze r = real_gaze_map(drive, frame, kGazeWorkWidth, wh, settings_);
      if (r.map.empty()) { g.map = blob(); g.fallback = true; }
      else g.map = crop_map(r.map, spec_);
      return g;
    }
    case GazeVariant::estimated: {
      if (!estimated_)
        throw InputError(drive.path().string(), 0, "", "the estimated variant needs estimated gaze maps: run `gazedrop gaze estimate` with a gaze model first");
      cv::Mat m = estimated_(drive, frame);
      if (m.empty()) { g.map = blob(); g.fallback = true; }
      else g.map = crop_map(m, spec_);
      return g;
    }
  }
  return g;
}

}  // namespace gd
