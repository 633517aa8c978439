#include "core/train/gaze_provider.hpp"

#include <cmath>
#include <memory>

#include "core/gaze/estimated_gaze.hpp"

namespace gd {

EstimatedMapFn estimated_map_fn(std::optional<std::string> model_identity, std::optional<std::filesystem::path> gaze_model) {
  auto shared = std::make_shared<SharedEstimatedGaze>(std::move(model_identity), std::move(gaze_model));
  return [shared](const Drive& drive, long frame) { return shared->map(drive, frame); };
}

using nn::DropoutVariant;

static int work_height(int w, int h) {
  return std::max(1, static_cast<int>(std::lround(kGazeWorkWidth * static_cast<double>(h) / w)));
}

GazeProvider::GazeProvider(DropoutVariant variant, nn::InputSpec spec, GazeMapSettings settings, EstimatedMapFn estimated)
    : variant_(variant), spec_(spec), settings_(settings), estimated_(std::move(estimated)) {}

FrameGaze GazeProvider::for_frame(const Drive& drive, long frame) const {
  const int wh = work_height(drive.meta().width, drive.meta().height);
  auto blob = [&] { return nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_); };
  FrameGaze g;
  switch (variant_) {
    case DropoutVariant::uniform: return g;
    case DropoutVariant::blob: g.map = blob(); return g;
    case DropoutVariant::real: {
      RealGaze r = real_gaze_map(drive, frame, kGazeWorkWidth, wh, settings_);
      if (r.map.empty()) { g.map = blob(); g.fallback = true; }
      else g.map = nn::crop_map(r.map, spec_);
      return g;
    }
    case DropoutVariant::estimated: {
      if (!estimated_)
        throw InputError(drive.path().string(), 0, "",
                         "the estimated variant needs estimated gaze maps: run `gazedrop gaze estimate` with a gaze model first");
      cv::Mat m = estimated_(drive, frame);
      if (m.empty()) { g.map = blob(); g.fallback = true; }
      else g.map = nn::crop_map(m, spec_);
      return g;
    }
  }
  return g;
}

}  // namespace gd
