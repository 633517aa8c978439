// Drawing primitives of the renderer: world- or camera-space polygons clipped at the near plane,
// projected with sub-pixel precision and filled flat with OpenCV (no anti-aliasing: the renderer
// draws at a multiple of the output size and averages down). Optionally fills a class mask too.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/sim/camera.hpp"

namespace gd::sim {

// What a pixel shows; the renderer's optional label image holds these values.
enum class PixelClass : std::uint8_t { sky = 0, skyline = 1, ground = 2, road = 3, marking = 4, car = 5, object = 6 };

struct WorldPoint {
  double x = 0, y = 0, z = 0;
};

class Painter {
 public:
  static constexpr int shift = 3;  // fixed-point bits of the vertex coordinates handed to OpenCV

  void begin(cv::Mat* image, cv::Mat* labels, const Camera* camera);
  const Camera& camera() const { return *camera_; }

  // Convex polygons. A world polygon is clipped at the near plane before projection.
  void fill_world(const WorldPoint* pts, int n, int tone, PixelClass cls);
  void fill_camera(const CamPoint* pts, int n, int tone, PixelClass cls);
  void fill_image(const double* uv, int n, int tone, PixelClass cls);  // uv: u0, v0, u1, v1, ...
  // Any simple polygon (e.g. a skyline), in image coordinates.
  void fill_image_nonconvex(const std::vector<double>& uv, int tone, PixelClass cls);
  void ellipse(double u, double v, double rx, double ry, int tone, PixelClass cls);
  // A vertical rectangle facing the camera from `base` up to height `top` (m), half width `half` (m).
  void billboard(double wx, double wy, double base, double top, double half, int tone, PixelClass cls);

 private:
  cv::Mat* image_ = nullptr;
  cv::Mat* labels_ = nullptr;
  const Camera* camera_ = nullptr;
  std::vector<CamPoint> clip_a_, clip_b_;
  std::vector<cv::Point> pts_;
  std::vector<std::vector<cv::Point>> poly_;
  void fill_points(int tone, PixelClass cls);
};

int clamp_tone(double v);

}  // namespace gd::sim
