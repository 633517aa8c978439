// The map G that modulates dropout, per frame, for a dropout variant (docs/method.md): uniform
// (a constant: no map), real (the recorded gaze), estimated (the gaze network's output), blob (a
// centre Gaussian). Every map comes out through the same crop as the image (core/nn/input_spec.hpp).
#pragma once
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "core/drive/drive.hpp"
#include "core/gaze/gaze_map.hpp"
#include "core/nn/driving_model.hpp"

namespace gd {

struct FrameGaze {
  cv::Mat map;            // CV_32F map_height x map_width, through the crop; empty = constant G
  bool fallback = false;  // real/estimated without data for this frame: the centre blob stands in
};

// Estimated maps of a drive's frame covering the whole frame (CV_32F, any size); empty when absent.
// Called from several threads at once (PreparedFrames::build).
using EstimatedMapFn = std::function<cv::Mat(const Drive&, long frame)>;

// The estimated maps of core/gaze/estimated_gaze.hpp's SharedEstimatedGaze as an EstimatedMapFn: the
// cache of the model with `model_identity`; else, when `gaze_model` is given, the cache of that model
// else the model run on demand; with neither, each drive's dataset's gaze_model the same way, else the
// newest cache.
EstimatedMapFn estimated_map_fn(std::optional<std::string> model_identity,
                                std::optional<std::filesystem::path> gaze_model = std::nullopt);

// For `train --variant estimated`, `eval --test-gaze estimated` and the report: the estimated maps of
// the drives of `dataset` (a dataset or one drive; `seen_only`: the seen tracks' drives) from
// `gaze_model` (which must load: require_usable_gaze_model), else the dataset's gaze model
// (gaze_model_for): its maps cached by `gazedrop gaze estimate` where they exist, else the model run on
// the frames. Without any gaze model: the newest cache common to every drive. Throws InputError for a
// damaged gaze model, or, without one, naming the drives without maps and the `gazedrop gaze estimate`
// command that makes them.
struct EstimatedMaps {
  std::string identity;  // the gaze model's, or the common cache's
  EstimatedMapFn fn;
  std::string note;  // how many drives have no cached maps of the model (so they are computed), or ""
};
EstimatedMaps estimated_maps_for(const std::filesystem::path& dataset,
                                 const std::optional<std::filesystem::path>& gaze_model, bool seen_only);

class GazeProvider {
 public:
  GazeProvider(nn::DropoutVariant variant, nn::InputSpec spec, GazeMapSettings settings = {},
               EstimatedMapFn estimated = nullptr);
  nn::DropoutVariant variant() const { return variant_; }
  // Throws InputError for the estimated variant when no estimated source was given.
  FrameGaze for_frame(const Drive& drive, long frame) const;

  // The same for a frame outside any drive (closed-loop driving): the real map from eye-tracker
  // `samples` (sorted by time) in the window ending at `t`, the estimate from `estimated` (a
  // full-frame map, any size; empty when absent).
  struct ImageSources {
    const std::vector<GazeSample>* samples = nullptr;
    double t = 0;
    std::function<cv::Mat()> estimated;
  };
  FrameGaze for_image(int frame_width, int frame_height, const ImageSources& sources) const;

 private:
  // A full-frame map (or, when empty, the centre blob as a fallback) through the crop.
  FrameGaze through_crop(const cv::Mat& full_frame_map, int work_height) const;
  nn::DropoutVariant variant_;
  nn::InputSpec spec_;
  GazeMapSettings settings_;
  EstimatedMapFn estimated_;
};

// Full-frame maps are made at this width (height by the frame's aspect), then cropped.
constexpr int kGazeWorkWidth = 200;

}  // namespace gd
