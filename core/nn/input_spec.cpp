#include "core/nn/input_spec.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gd::nn {

nlohmann::json input_spec_json(const InputSpec& in, bool with_gaze_map) {
  nlohmann::json j = {
      {"crop", {{"top", in.crop_top}, {"bottom", in.crop_bottom}, {"left", in.crop_left}, {"right", in.crop_right}}},
      {"width", in.width},
      {"height", in.height},
      {"channels", in.channels},
      {"resize", in.resize},
      {"normalisation", {{"rule", in.normalisation}, {"scale", in.scale}, {"shift", in.shift}}}};
  if (with_gaze_map) j["gaze_map"] = {{"width", in.map_width}, {"height", in.map_height}};
  return j;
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

template <class T>
static void normalise(const T* x, std::size_t n, const InputSpec& s, float* out) {
  const float scale = static_cast<float>(s.scale);
  if (s.normalisation == "scale_shift") {
    const float shift = static_cast<float>(s.shift);
    for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<float>(x[i]) * scale + shift;
    return;
  }
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += x[i];
  const float mean = static_cast<float>(sum / static_cast<double>(n));
  for (std::size_t i = 0; i < n; ++i) out[i] = (static_cast<float>(x[i]) - mean) * scale;
}

void normalise_pixels(const std::uint8_t* p, std::size_t n, const InputSpec& s, float* out) { normalise(p, n, s, out); }
void normalise_values(const float* v, std::size_t n, const InputSpec& s, float* out) { normalise(v, n, s, out); }

cv::Mat crop_map(const cv::Mat& map, const InputSpec& s) {
  if (map.empty()) return {};
  cv::Mat out;
  cv::resize(map(crop_rect(s, map.cols, map.rows)), out, cv::Size(s.map_width, s.map_height), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace gd::nn
