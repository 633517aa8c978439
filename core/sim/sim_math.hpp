// Small numeric helpers that the simulator's parts share.
#pragma once
#include <algorithm>
#include <cmath>

namespace gd::sim {

inline constexpr double deg = M_PI / 180.0;  // radians per degree

// The minimum-jerk profile from 0 to 1 over u in [0, 1] (clamped outside): lane changes and saccades.
inline double minimum_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 - 15 * u + 6 * u * u);
}

}  // namespace gd::sim
