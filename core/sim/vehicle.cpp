#include "core/sim/vehicle.hpp"

#include <algorithm>
#include <cmath>

namespace gd::sim {

void bicycle_step(VehicleState& st, const VehicleSpec& spec, double steer_command, double accel, double dt) {
  const double limit = spec.max_steer_deg * M_PI / 180.0;
  const double rate = spec.steer_rate_deg_s * M_PI / 180.0 * dt;
  const double target = std::clamp(steer_command, -limit, limit);
  st.steer += std::clamp(target - st.steer, -rate, rate);
  const double v0 = st.speed;
  st.speed = std::max(0.0, st.speed + accel * dt);
  const double v = 0.5 * (v0 + st.speed);
  // Exact integration for constant steering over the step (an arc of curvature tan(steer) / L).
  const double k = std::tan(st.steer) / spec.wheelbase;
  const double ds = v * dt;
  const double dh = k * ds;
  if (std::fabs(dh) < 1e-9) {
    st.x += ds * std::cos(st.heading + 0.5 * dh);
    st.y += ds * std::sin(st.heading + 0.5 * dh);
  } else {
    const double chord = 2.0 * std::sin(0.5 * dh) / k;
    st.x += chord * std::cos(st.heading + 0.5 * dh);
    st.y += chord * std::sin(st.heading + 0.5 * dh);
  }
  st.heading += dh;
}

double idm_acceleration(double v, double v0, double gap, double closing, const IdmParams& p) {
  const double free = 1.0 - std::pow(std::max(0.0, v) / std::max(0.1, v0), 4);
  const double desired_gap =
      p.min_gap + std::max(0.0, v * p.time_headway + v * closing / (2.0 * std::sqrt(p.max_accel * p.comfort_brake)));
  const double interaction = desired_gap / std::max(0.5, gap);
  const double a = p.max_accel * (free - interaction * interaction);
  return std::clamp(a, -p.max_brake, p.max_accel);
}

bool boxes_overlap(const OrientedBox& a, const OrientedBox& b) {
  // Separating axis test over the two boxes' four edge normals.
  const double ca = std::cos(a.heading), sa = std::sin(a.heading);
  const double cb = std::cos(b.heading), sb = std::sin(b.heading);
  const double axes[4][2] = {{ca, sa}, {-sa, ca}, {cb, sb}, {-sb, cb}};
  const double dx = b.cx - a.cx, dy = b.cy - a.cy;
  for (const auto& ax : axes) {
    const double ra =
        a.half_length * std::fabs(ca * ax[0] + sa * ax[1]) + a.half_width * std::fabs(-sa * ax[0] + ca * ax[1]);
    const double rb =
        b.half_length * std::fabs(cb * ax[0] + sb * ax[1]) + b.half_width * std::fabs(-sb * ax[0] + cb * ax[1]);
    if (std::fabs(dx * ax[0] + dy * ax[1]) > ra + rb) return false;
  }
  return true;
}

}  // namespace gd::sim
