#include "core/gaze/gaze_map.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/drive/image_header.hpp"
#include "core/gaze/gaze_map_dense.hpp"

namespace gd {

std::vector<GazePoint> gaze_points_in_window(const std::vector<GazeSample>& samples, double t, double window_s) {
  auto first = std::lower_bound(samples.begin(), samples.end(), t - window_s,
                                [](const GazeSample& s, double v) { return s.t < v; });
  std::vector<GazePoint> out;
  for (auto it = first; it != samples.end() && it->t <= t; ++it)
    if (it->valid) out.push_back({it->x, it->y, it->t});
  return out;
}

// sum_i g_y,i(r) * g_x,i(c): a separable sum of ~30 Gaussians, computed with plain loops. Not
// cv::gemm: that calls the system BLAS, whose thread pool (OpenBLAS) does not survive a fork in
// another thread of the TUI (docs/review-tui.md, "Background jobs").
cv::Mat gaze_map_from_points(const std::vector<GazePoint>& points, int width, int height, double sigma_frac) {
  if (points.empty() || width <= 0 || height <= 0) return {};
  if (points.size() > gaze_map_direct_limit) return gaze_map_from_many_points(points, width, height, sigma_frac);
  const int n = static_cast<int>(points.size());
  const double sigma = std::max(1e-6, sigma_frac * width);
  const double inv2s2 = 1.0 / (2 * sigma * sigma);
  std::vector<float> gy(static_cast<std::size_t>(height) * n), gx(static_cast<std::size_t>(n) * width);
  for (int i = 0; i < n; ++i) {
    const double cx = points[static_cast<std::size_t>(i)].x * width,
                 cy = points[static_cast<std::size_t>(i)].y * height;
    for (int r = 0; r < height; ++r) {
      double d = r + 0.5 - cy;
      gy[static_cast<std::size_t>(r) * n + i] = static_cast<float>(std::exp(-d * d * inv2s2));
    }
    float* row = gx.data() + static_cast<std::size_t>(i) * width;
    for (int c = 0; c < width; ++c) {
      double d = c + 0.5 - cx;
      row[c] = static_cast<float>(std::exp(-d * d * inv2s2));
    }
  }
  cv::Mat map(height, width, CV_32F, cv::Scalar(0));
  double sum = 0;
  for (int r = 0; r < height; ++r) {
    float* out = map.ptr<float>(r);
    for (int i = 0; i < n; ++i) {
      const float a = gy[static_cast<std::size_t>(r) * n + i];
      const float* g = gx.data() + static_cast<std::size_t>(i) * width;
      for (int c = 0; c < width; ++c) out[c] += a * g[c];
    }
    for (int c = 0; c < width; ++c) sum += out[c];
  }
  if (!(sum > 0)) return {};
  map *= 1.0 / sum;
  return map;
}

cv::Mat center_blob(int width, int height, double sigma_frac) {
  return gaze_map_from_points({{0.5f, 0.5f, 0.0}}, width, height, sigma_frac);
}

cv::Mat load_gaze_map_png(const std::filesystem::path& path, int width, int height) {
  // The header first: a file of a few bytes can claim a huge image (or be another format that
  // OpenCV would decode), and decoding it would take seconds and gigabytes.
  std::string why;
  const auto header = read_image_header(path, &why);
  if (!header || header->kind != FrameKind::png)
    throw InputError(path.string(), 0, "",
                     "expected a PNG gaze map, found a file that " + (header ? "is a JPEG" : why));
  if (header->width > kMaxGazeMapSide || header->height > kMaxGazeMapSide)
    throw InputError(path.string(), 0, "size",
                     "expected a gaze map of at most " + std::to_string(kMaxGazeMapSide) + "x" +
                         std::to_string(kMaxGazeMapSide) + ", found " + std::to_string(header->width) + "x" +
                         std::to_string(header->height));
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  if (m.empty())
    throw InputError(path.string(), 0, "", "cannot decode the gaze map (missing, truncated or not an image)");
  cv::Mat f;
  m.convertTo(f, CV_32F);
  if (f.cols != width || f.rows != height) cv::resize(f, f, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  cv::max(f, 0.0, f);
  double sum = cv::sum(f)[0];
  if (!(sum > 0)) return {};
  f *= 1.0 / sum;
  return f;
}

RealGaze real_gaze_map(const Drive& drive, long frame, int width, int height, const GazeMapSettings& s) {
  RealGaze g;
  if (drive.has_recorded_gaze_map(frame)) {
    g.map = load_gaze_map_png(drive.gaze_map_path(frame), width, height);
    g.recorded = !g.map.empty();
    if (g.recorded) return g;
  }
  if (frame < 0 || frame >= drive.frame_count()) return g;
  auto points = gaze_points_in_window(drive.gaze(), drive.frames()[static_cast<std::size_t>(frame)].t, s.window_s);
  g.points = static_cast<int>(points.size());
  g.map = gaze_map_from_points(points, width, height, s.sigma_frac);
  return g;
}

}  // namespace gd
