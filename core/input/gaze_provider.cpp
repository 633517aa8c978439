#include "core/input/gaze_provider.hpp"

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

FrameGaze GazeProvider::through_crop(const cv::Mat& full_frame_map, int wh) const {
  FrameGaze g;
  if (full_frame_map.empty()) {
    g.map = nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_);
    g.fallback = true;
  } else {
    g.map = nn::crop_map(full_frame_map, spec_);
  }
  return g;
}

FrameGaze GazeProvider::for_frame(const Drive& drive, long frame) const {
  const int wh = work_height(drive.meta().width, drive.meta().height);
  switch (variant_) {
    case DropoutVariant::uniform: return {};
    case DropoutVariant::blob: return {nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_), false};
    case DropoutVariant::real: return through_crop(real_gaze_map(drive, frame, kGazeWorkWidth, wh, settings_).map, wh);
    case DropoutVariant::estimated:
      if (!estimated_)
        throw InputError(drive.path().string(), 0, "",
                         "the estimated variant needs estimated gaze maps: run `gazedrop gaze estimate` with a gaze model first");
      return through_crop(estimated_(drive, frame), wh);
  }
  return {};
}

FrameGaze GazeProvider::for_image(int frame_width, int frame_height, const ImageSources& sources) const {
  const int wh = work_height(frame_width, frame_height);
  switch (variant_) {
    case DropoutVariant::uniform: return {};
    case DropoutVariant::blob: return {nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_), false};
    case DropoutVariant::real: {
      if (!sources.samples) return through_crop({}, wh);
      const auto points = gaze_points_in_window(*sources.samples, sources.t, settings_.window_s);
      return through_crop(gaze_map_from_points(points, kGazeWorkWidth, wh, settings_.sigma_frac), wh);
    }
    case DropoutVariant::estimated:
      if (!sources.estimated)
        throw InputError("", 0, "--gaze-model", "the estimated variant needs a gaze network to estimate the gaze");
      return through_crop(sources.estimated(), wh);
  }
  return {};
}

}  // namespace gd
