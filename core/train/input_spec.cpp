#include "core/train/input_spec.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace gd {

nlohmann::json InputSpec::to_json() const {
  return {{"crop", {{"top", crop_top}, {"bottom", crop_bottom}, {"left", crop_left}, {"right", crop_right}}},
          {"width", width},
          {"height", height},
          {"color", "gray"},
          {"resize", "INTER_AREA"},
          {"normalisation", "per image (x - mean(x)) / 255"},
          {"gaze_map", {{"width", map_width}, {"height", map_height}}}};
}

InputSpec InputSpec::from_json(const nlohmann::json& j) {
  InputSpec s;
  if (j.contains("crop")) {
    const auto& c = j["crop"];
    s.crop_top = c.value("top", s.crop_top);
    s.crop_bottom = c.value("bottom", s.crop_bottom);
    s.crop_left = c.value("left", s.crop_left);
    s.crop_right = c.value("right", s.crop_right);
  }
  s.width = j.value("width", s.width);
  s.height = j.value("height", s.height);
  if (j.contains("gaze_map")) {
    s.map_width = j["gaze_map"].value("width", s.map_width);
    s.map_height = j["gaze_map"].value("height", s.map_height);
  }
  return s;
}

cv::Rect crop_rect(const InputSpec& s, int w, int h) {
  int x0 = static_cast<int>(std::lround(s.crop_left * w)), x1 = static_cast<int>(std::lround(s.crop_right * w));
  int y0 = static_cast<int>(std::lround(s.crop_top * h)), y1 = static_cast<int>(std::lround(s.crop_bottom * h));
  x0 = std::clamp(x0, 0, w - 1);
  y0 = std::clamp(y0, 0, h - 1);
  x1 = std::clamp(x1, x0 + 1, w);
  y1 = std::clamp(y1, y0 + 1, h);
  return {x0, y0, x1 - x0, y1 - y0};
}

cv::Mat prepare_image(const cv::Mat& frame, const InputSpec& s) {
  cv::Mat gray = frame;
  if (frame.channels() == 3) cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  cv::Mat out;
  cv::resize(gray(crop_rect(s, gray.cols, gray.rows)), out, cv::Size(s.width, s.height), 0, 0, cv::INTER_AREA);
  return out;
}

void normalise_image(const std::uint8_t* p, std::size_t n, float* out) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += p[i];
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) out[i] = (static_cast<float>(p[i]) - mean) * (1.0f / 255.0f);
}

cv::Mat crop_map(const cv::Mat& map, const InputSpec& s) {
  if (map.empty()) return {};
  cv::Mat out;
  cv::resize(map(crop_rect(s, map.cols, map.rows)), out, cv::Size(s.map_width, s.map_height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace gd
