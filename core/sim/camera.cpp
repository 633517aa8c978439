#include "core/sim/camera.hpp"

#include <cmath>
#include <limits>

namespace gd::sim {

Camera::Camera(int width, int height, CameraSpec spec) : width_(width), height_(height), spec_(spec) {
  focal_ = 0.5 * width / std::tan(0.5 * spec.hfov_deg * M_PI / 180.0);
  cx_ = 0.5 * width;
  cy_ = 0.5 * height;
  // Horizon row = cy - f tan(pitch)  =>  pitch = atan((cy - horizon) / f).
  pitch_ = std::atan((cy_ - spec.horizon_fraction * height) / focal_);
  sin_pitch_ = std::sin(pitch_);
  cos_pitch_ = std::cos(pitch_);
  tan_pitch_ = std::tan(pitch_);
}

void Camera::set_pose(double rear_x, double rear_y, double heading) {
  ch_ = std::cos(heading);
  sh_ = std::sin(heading);
  ex_ = rear_x + spec_.eye_forward * ch_;
  ey_ = rear_y + spec_.eye_forward * sh_;
  heading_ = heading;
}

void Camera::set_eye(double eye_x, double eye_y, double heading) {
  ch_ = std::cos(heading);
  sh_ = std::sin(heading);
  ex_ = eye_x;
  ey_ = eye_y;
  heading_ = heading;
}

CamPoint Camera::to_camera(double wx, double wy, double wz) const {
  const double dx = wx - ex_, dy = wy - ey_;
  const double fwd = dx * ch_ + dy * sh_;
  const double right = -dx * sh_ + dy * ch_;
  const double up = wz - spec_.eye_height;
  return {right, -fwd * sin_pitch_ - up * cos_pitch_, fwd * cos_pitch_ - up * sin_pitch_};
}

bool Camera::project(double wx, double wy, double wz, double& u, double& v) const {
  const CamPoint p = to_camera(wx, wy, wz);
  if (p.z < 0.05) return false;
  image_of(p, u, v);
  return true;
}

bool Camera::project_direction(double azimuth, double elevation, double& u, double& v) const {
  const double rel = azimuth - heading_;
  const double fwd = std::cos(elevation) * std::cos(rel);
  const double right = std::cos(elevation) * std::sin(rel);
  const double up = std::sin(elevation);
  const double z = fwd * cos_pitch_ - up * sin_pitch_;
  if (z < 0.05) return false;
  u = cx_ + focal_ * right / z;
  v = cy_ + focal_ * (-fwd * sin_pitch_ - up * cos_pitch_) / z;
  return true;
}

double Camera::ground_distance_at_row(double v) const {
  const double t = (v - cy_) / focal_;
  const double denom = t * cos_pitch_ + sin_pitch_;
  if (denom <= 1e-9) return std::numeric_limits<double>::infinity();
  return spec_.eye_height * (cos_pitch_ - t * sin_pitch_) / denom;
}

double Camera::degrees_per_pixel() const { return 180.0 / M_PI / focal_; }

}  // namespace gd::sim
