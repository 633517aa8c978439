// How a drive frame becomes PilotNet's input, and how its gaze map follows it exactly (recorded in
// the model file's header, docs/model-format.md):
// 1. colour -> gray (cv::COLOR_BGR2GRAY);
// 2. crop the band of rows [crop_top, crop_bottom) x columns [crop_left, crop_right) (fractions of
//    the frame, rounded to the nearest pixel and clamped to at least one pixel: crop_rect, the rule in
//    docs/training.md): it holds the road and the horizon, where the driver's far and tangent-point
//    gaze sits (the simulator's horizon is at 0.37 of the height);
// 3. resize to 200 x 66 with cv::resize(INTER_AREA), kept as 8-bit;
// 4. after augmentation, normalise: rule "per_image_mean": x' = (x - mean(x)) * scale (scale 1/255:
//    zero mean, unit range); rule "scale_shift": x' = x * scale + shift.
// A gaze map covering the whole frame goes through the same crop (same fractions) and is resized to
// map_width x map_height (INTER_AREA), so that mask and features stay aligned.
#pragma once
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace gd::nn {

struct InputSpec {
  double crop_top = 0.25, crop_bottom = 0.95, crop_left = 0.0, crop_right = 1.0;
  int width = 200, height = 66, channels = 1;
  std::string resize = "INTER_AREA";
  std::string normalisation = "per_image_mean";  // or "scale_shift"
  double scale = 1.0 / 255.0, shift = 0.0;
  int map_width = 100, map_height = 33;  // stored gaze maps; the dropout layers resize them
  bool operator==(const InputSpec&) const = default;
};

// The model file's "input" header object (docs/model-format.md); the gaze map size only for driving
// models, whose dropout reads it.
nlohmann::json input_spec_json(const InputSpec& s, bool with_gaze_map);

// The crop band of a w x h frame in pixels.
cv::Rect crop_rect(const InputSpec& s, int frame_width, int frame_height);
// Steps 1-3: an 8-bit gray or BGR frame -> CV_8U height x width.
cv::Mat prepare_image(const cv::Mat& frame, const InputSpec& s);
// Step 4 on 8-bit pixels, or on values already in the 0..255 range (after augmentation).
void normalise_pixels(const std::uint8_t* pixels, std::size_t n, const InputSpec& s, float* out);
void normalise_values(const float* values, std::size_t n, const InputSpec& s, float* out);
// A full-frame map (any size, CV_32F) through the same crop at map_width x map_height; empty stays empty.
cv::Mat crop_map(const cv::Mat& full_frame_map, const InputSpec& s);

}  // namespace gd::nn
