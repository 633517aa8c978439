// Vehicle kinematics: the kinematic bicycle model of the ego car (reference point: the rear axle),
// the steering actuator (rate and angle limits), the Intelligent Driver Model used for speed
// keeping by the ego's cruise control and by traffic, and oriented-box overlap for collisions.
#pragma once

namespace gd::sim {

struct VehicleSpec {
  double wheelbase = 2.7;  // m
  double length = 4.6, width = 1.85;
  double rear_overhang = 0.95;   // rear bumper behind the rear axle, m
  double max_steer_deg = 35;     // road-wheel angle limit
  double steer_rate_deg_s = 30;  // road-wheel angle rate limit (a brisk human at the wheel)
  // The body centre, ahead of the rear axle.
  double centre_offset() const { return 0.5 * length - rear_overhang; }
};

struct VehicleState {
  double x = 0, y = 0, heading = 0;  // rear axle, world frame (road.hpp)
  double speed = 0;                  // m/s
  double steer = 0;                  // road-wheel angle, radians, + right
};

// Moves the steering towards `steer_command` (radians) within the rate limit, then integrates the
// bicycle model over dt with longitudinal acceleration `accel` (speed stays >= 0).
void bicycle_step(VehicleState& state, const VehicleSpec& spec, double steer_command, double accel, double dt);

struct IdmParams {
  double max_accel = 1.2;  // m/s^2
  double comfort_brake = 2.5;
  double time_headway = 1.5;  // s
  double min_gap = 6;         // m, bumper to bumper at standstill
  double max_brake = 8;       // physical limit
};

// IDM acceleration for speed v with desired speed v0, bumper gap `gap` (m; use a large value
// when there is no leader) and closing speed v - v_leader.
double idm_acceleration(double v, double v0, double gap, double closing, const IdmParams& p);

struct OrientedBox {
  double cx = 0, cy = 0, heading = 0, half_length = 0, half_width = 0;
};
bool boxes_overlap(const OrientedBox& a, const OrientedBox& b);

}  // namespace gd::sim
