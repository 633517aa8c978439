#include "core/sim/painter.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace gd::sim {

namespace {
constexpr double near_plane = 0.3;  // m
constexpr double scale = 1 << Painter::shift;
constexpr double max_coord = 1.0e5;  // keeps fixed-point coordinates far from int overflow

cv::Point fixed_point(double u, double v) {
  return {cvRound(std::clamp(u, -max_coord, max_coord) * scale), cvRound(std::clamp(v, -max_coord, max_coord) * scale)};
}
}  // namespace

int clamp_tone(double v) { return static_cast<int>(std::clamp(std::lround(v), 0L, 255L)); }

void Painter::begin(cv::Mat* image, cv::Mat* labels, const Camera* camera) {
  image_ = image;
  labels_ = labels;
  camera_ = camera;
}

void Painter::fill_points(int tone, PixelClass cls) {
  if (pts_.size() < 3) return;
  // Skip polygons entirely outside the image (most of the far scenery to the sides).
  int x0 = pts_[0].x, x1 = x0, y0 = pts_[0].y, y1 = y0;
  for (const auto& p : pts_) {
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  }
  if (x1 < 0 || y1 < 0 || x0 >= (image_->cols << shift) || y0 >= (image_->rows << shift)) return;
  cv::fillConvexPoly(*image_, pts_.data(), static_cast<int>(pts_.size()), cv::Scalar(tone), cv::LINE_8, shift);
  if (labels_)
    cv::fillConvexPoly(*labels_, pts_.data(), static_cast<int>(pts_.size()), cv::Scalar(static_cast<int>(cls)),
                       cv::LINE_8, shift);
}

void Painter::fill_camera(const CamPoint* pts, int n, int tone, PixelClass cls) {
  // Sutherland-Hodgman against z >= near_plane.
  clip_a_.assign(pts, pts + n);
  clip_b_.clear();
  bool all_in = true;
  for (const auto& p : clip_a_) all_in = all_in && p.z >= near_plane;
  if (!all_in) {
    for (std::size_t i = 0; i < clip_a_.size(); ++i) {
      const CamPoint& a = clip_a_[i];
      const CamPoint& b = clip_a_[(i + 1) % clip_a_.size()];
      const bool ain = a.z >= near_plane, bin = b.z >= near_plane;
      if (ain) clip_b_.push_back(a);
      if (ain != bin) {
        const double t = (near_plane - a.z) / (b.z - a.z);
        clip_b_.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), near_plane});
      }
    }
    clip_a_.swap(clip_b_);
  }
  if (clip_a_.size() < 3) return;
  pts_.clear();
  for (const auto& p : clip_a_) {
    double u, v;
    camera_->image_of(p, u, v);
    pts_.push_back(fixed_point(u, v));
  }
  fill_points(tone, cls);
}

void Painter::fill_world(const WorldPoint* pts, int n, int tone, PixelClass cls) {
  CamPoint cam[16];
  n = std::min(n, 16);
  for (int i = 0; i < n; ++i) cam[i] = camera_->to_camera(pts[i].x, pts[i].y, pts[i].z);
  fill_camera(cam, n, tone, cls);
}

void Painter::fill_image(const double* uv, int n, int tone, PixelClass cls) {
  pts_.clear();
  for (int i = 0; i < n; ++i) pts_.push_back(fixed_point(uv[2 * i], uv[2 * i + 1]));
  fill_points(tone, cls);
}

void Painter::fill_image_nonconvex(const std::vector<double>& uv, int tone, PixelClass cls) {
  if (poly_.empty()) poly_.resize(1);
  auto& pts = poly_[0];
  pts.clear();
  for (std::size_t i = 0; i + 1 < uv.size(); i += 2) pts.push_back(fixed_point(uv[i], uv[i + 1]));
  if (pts.size() < 3) return;
  cv::fillPoly(*image_, poly_, cv::Scalar(tone), cv::LINE_8, shift);
  if (labels_) cv::fillPoly(*labels_, poly_, cv::Scalar(static_cast<int>(cls)), cv::LINE_8, shift);
}

void Painter::ellipse(double u, double v, double rx, double ry, int tone, PixelClass cls) {
  if (rx <= 0.05 || ry <= 0.05) return;
  const int n = std::clamp(static_cast<int>(std::max(rx, ry) * 1.5), 6, 28);
  pts_.clear();
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    pts_.push_back(fixed_point(u + rx * std::cos(a), v + ry * std::sin(a)));
  }
  fill_points(tone, cls);
}

void Painter::billboard(double wx, double wy, double base, double top, double half, int tone, PixelClass cls) {
  const CamPoint b = camera_->to_camera(wx, wy, base);
  const CamPoint t = camera_->to_camera(wx, wy, top);
  // Vertical in the world: offset sideways in camera x, which stays horizontal in the image.
  const CamPoint quad[4] = {
      {b.x - half, b.y, b.z}, {b.x + half, b.y, b.z}, {t.x + half, t.y, t.z}, {t.x - half, t.y, t.z}};
  fill_camera(quad, 4, tone, cls);
}

}  // namespace gd::sim
