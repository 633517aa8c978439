#include "core/input/gaze_provider.hpp"

#include <cmath>
#include <memory>

#include "core/drive/dataset.hpp"
#include "core/gaze/estimated_gaze.hpp"
#include "core/gaze/gaze_cache.hpp"
#include "core/nn/gaze_model.hpp"

namespace gd {

EstimatedMapFn estimated_map_fn(std::optional<std::string> model_identity,
                                std::optional<std::filesystem::path> gaze_model) {
  auto shared = std::make_shared<SharedEstimatedGaze>(std::move(model_identity), std::move(gaze_model));
  return [shared](const Drive& drive, long frame) { return shared->map(drive, frame); };
}

using nn::DropoutVariant;

static int work_height(int w, int h) {
  return std::max(1, static_cast<int>(std::lround(kGazeWorkWidth * static_cast<double>(h) / w)));
}

GazeProvider::GazeProvider(DropoutVariant variant, nn::InputSpec spec, GazeMapSettings settings,
                           EstimatedMapFn estimated)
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
    case DropoutVariant::uniform:
      return {};
    case DropoutVariant::blob:
      return {nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_), false};
    case DropoutVariant::real:
      return through_crop(real_gaze_map(drive, frame, kGazeWorkWidth, wh, settings_).map, wh);
    case DropoutVariant::estimated:
      if (!estimated_)
        throw InputError(
            drive.path().string(), 0, "",
            "the estimated variant needs estimated gaze maps: run `gazedrop gaze estimate` with a gaze model first");
      return through_crop(estimated_(drive, frame), wh);
  }
  return {};
}

FrameGaze GazeProvider::for_image(int frame_width, int frame_height, const ImageSources& sources) const {
  const int wh = work_height(frame_width, frame_height);
  switch (variant_) {
    case DropoutVariant::uniform:
      return {};
    case DropoutVariant::blob:
      return {nn::crop_map(center_blob(kGazeWorkWidth, wh), spec_), false};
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

EstimatedMaps estimated_maps_for(const std::filesystem::path& dataset,
                                 const std::optional<std::filesystem::path>& gaze_model, bool seen_only) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  if (gaze_model) require_usable_gaze_model(*gaze_model, "--gaze-model");
  std::optional<fs::path> model;
  if (is_drive_folder(dataset)) {
    dirs.push_back(dataset);
    model = gaze_model_for_drive(dataset, gaze_model, MissingGazeModel::none);
  } else {
    Problems ignored;
    Dataset ds = Dataset::open(dataset, ignored);
    model = gaze_model_for(gaze_model, &ds, MissingGazeModel::none);
    for (const auto& dir : ds.drive_dirs()) {
      if (seen_only) {
        Problems p;
        Drive d = Drive::open(dir, p, 1u << 20);
        if (ds.split_of(d.meta().track) != TrackSplit::seen) continue;
      }
      dirs.push_back(dir);
    }
  }
  EstimatedMaps out;
  if (!model) {
    // No gaze model: the maps cached for every drive (the newest common cache), refused naming the command.
    out.identity = require_cached_estimates(dirs, model, dataset);
    out.fn = estimated_map_fn(out.identity);
    return out;
  }
  // A gaze model: its cached maps where `gaze estimate` made them, else the model run on the frames.
  out.identity = nn::gaze_model_identity(*model);
  nn::ThreadPool check_pool(1);
  (void)nn::load_gaze_model(*model, check_pool);  // refuse a damaged model here, naming the check
  long uncached = 0;
  for (const auto& dir : dirs) {
    Problems p;
    Drive d = Drive::open(dir, p, 1u << 20);
    if (!read_estimated_gaze_cache(d, out.identity)) ++uncached;
  }
  if (uncached > 0)
    out.note = std::to_string(uncached) + " of " + std::to_string(dirs.size()) +
               " drives have no cached maps of gaze model " + model->string() +
               ": computing them from the model (`gazedrop gaze estimate` caches them)";
  out.fn = estimated_map_fn(std::nullopt, *model);
  return out;
}

}  // namespace gd
