// How a drive frame becomes PilotNet's input, and how its gaze map follows it exactly:
// 1. colour -> gray (cv::COLOR_BGR2GRAY);
// 2. crop the band of rows [crop_top, crop_bottom) x columns [crop_left, crop_right) (fractions of
//    the frame, rounded to the nearest pixel): it holds the road and the horizon, where the
//    driver's far and tangent-point gaze sits;
// 3. resize to 200 x 66 with cv::resize(INTER_AREA), kept as 8-bit;
// 4. after augmentation, per image: x' = (x - mean(x)) / 255 (zero mean, unit range).
// A gaze map covering the whole frame goes through the same crop (same fractions) before it is
// resized to the map size, so that mask and features stay aligned.
#pragma once
#include <cstdint>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace gd {

struct InputSpec {
  double crop_top = 0.25, crop_bottom = 0.95, crop_left = 0.0, crop_right = 1.0;
  int width = 200, height = 66;          // network input
  int map_width = 100, map_height = 33;  // stored gaze maps (the dropout layers resize them)
  nlohmann::json to_json() const;
  static InputSpec from_json(const nlohmann::json& j);  // missing keys keep their defaults
  bool operator==(const InputSpec&) const = default;
};

// The crop band of a w x h frame in pixels.
cv::Rect crop_rect(const InputSpec& s, int frame_width, int frame_height);
// Steps 1-3: an 8-bit gray or BGR frame -> CV_8U height x width.
cv::Mat prepare_image(const cv::Mat& frame, const InputSpec& s);
// Step 4 into `out` (height * width floats).
void normalise_image(const std::uint8_t* pixels, std::size_t n, float* out);
// A full-frame map (any size, CV_32F) through the same crop, resized to map_width x map_height
// (INTER_AREA); empty stays empty.
cv::Mat crop_map(const cv::Mat& full_frame_map, const InputSpec& s);

}  // namespace gd
