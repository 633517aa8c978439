// The driver-view camera: a pinhole at eye height above the ego car, looking along the car's
// heading, pitched down so that the horizon sits at a chosen fraction of the image height.
// Defaults (docs/simulator.md): 60 deg horizontal field of view, eye 1.2 m above the road and 1.3 m
// ahead of the rear axle, horizon at 0.37 of the height (row 59.2 of 160, pitch 4.3 deg down).
// Camera coordinates: x right, y down, z depth (along the optical axis).
#pragma once

namespace gd::sim {

struct CameraSpec {
  double hfov_deg = 60;
  double horizon_fraction = 0.37;  // horizon row / image height
  double eye_height = 1.2;         // m above the road
  double eye_forward = 1.3;        // m ahead of the rear axle
};

struct CamPoint {
  double x = 0, y = 0, z = 0;
};

class Camera {
 public:
  Camera(int width, int height, CameraSpec spec = {});

  // Places the eye: the car's rear-axle position and heading (world frame, see road.hpp).
  void set_pose(double rear_x, double rear_y, double heading);
  // Places the eye directly (e.g. a copy of another camera's pose at a different resolution).
  void set_eye(double eye_x, double eye_y, double heading);

  int width() const { return width_; }
  int height() const { return height_; }
  double focal() const { return focal_; }
  double pitch() const { return pitch_; }  // radians, positive = down
  double horizon_row() const { return cy_ - focal_ * tan_pitch_; }
  const CameraSpec& spec() const { return spec_; }
  double eye_x() const { return ex_; }
  double eye_y() const { return ey_; }
  double heading() const { return heading_; }

  CamPoint to_camera(double wx, double wy, double wz) const;
  // Image position of a camera-space point (z must be > 0).
  void image_of(const CamPoint& p, double& u, double& v) const {
    u = cx_ + focal_ * p.x / p.z;
    v = cy_ + focal_ * p.y / p.z;
  }
  // Image position of a world point; false when it is behind the near plane.
  bool project(double wx, double wy, double wz, double& u, double& v) const;
  // Image position of a direction at infinity (world azimuth, elevation above the horizon).
  bool project_direction(double azimuth, double elevation, double& u, double& v) const;
  // The level distance ahead of the eye of the ground seen at image row v (infinite above the horizon).
  double ground_distance_at_row(double v) const;
  // Angles of an image displacement, for saccade amplitudes: degrees per pixel near the centre.
  double degrees_per_pixel() const;

 private:
  int width_, height_;
  CameraSpec spec_;
  double focal_, cx_, cy_, pitch_, sin_pitch_, cos_pitch_, tan_pitch_;
  double ex_ = 0, ey_ = 0, heading_ = 0, ch_ = 1, sh_ = 0;
};

}  // namespace gd::sim
