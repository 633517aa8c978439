#include "core/gaze/gaze_map_dense.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gd {

namespace {

cv::Mat gaussian_kernel(int radius, double sigma) {
  cv::Mat k(2 * radius + 1, 1, CV_32F);
  const double inv2s2 = 1.0 / (2 * sigma * sigma);
  for (int d = -radius; d <= radius; ++d) k.at<float>(d + radius) = static_cast<float>(std::exp(-d * d * inv2s2));
  return k;
}

}  // namespace

cv::Mat gaze_map_from_many_points(const std::vector<GazePoint>& points, int width, int height, double sigma_frac) {
  if (points.empty() || width <= 0 || height <= 0) return {};
  cv::Mat grid = cv::Mat::zeros(height, width, CV_32F);
  // Pixel centres are at (c + 0.5, r + 0.5): continuous index u = x * width - 0.5.
  auto split = [](double u, int n, int& i0, float& f) {
    u = std::clamp(u, 0.0, static_cast<double>(n - 1));
    i0 = std::min(static_cast<int>(std::floor(u)), n - 1);
    f = static_cast<float>(u - i0);
  };
  for (const GazePoint& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    int c0, r0;
    float fc, fr;
    split(static_cast<double>(p.x) * width - 0.5, width, c0, fc);
    split(static_cast<double>(p.y) * height - 0.5, height, r0, fr);
    const int c1 = std::min(c0 + 1, width - 1), r1 = std::min(r0 + 1, height - 1);
    grid.at<float>(r0, c0) += (1 - fr) * (1 - fc);
    grid.at<float>(r0, c1) += (1 - fr) * fc;
    grid.at<float>(r1, c0) += fr * (1 - fc);
    grid.at<float>(r1, c1) += fr * fc;
  }
  const double sigma = std::max(1e-6, sigma_frac * width);
  const int radius = static_cast<int>(std::ceil(5 * sigma));
  cv::Mat map;
  cv::sepFilter2D(grid, map, CV_32F, gaussian_kernel(std::min(radius, width), sigma),
                  gaussian_kernel(std::min(radius, height), sigma), cv::Point(-1, -1), 0, cv::BORDER_CONSTANT);
  double sum = cv::sum(map)[0];
  if (!(sum > 0)) return {};
  map *= 1.0 / sum;
  return map;
}

}  // namespace gd
