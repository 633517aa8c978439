// Small geometry helpers shared by the renderer's files (internal to core/sim).
#pragma once
#include <cmath>

#include "core/sim/painter.hpp"
#include "core/sim/road.hpp"

namespace gd::sim {

// A cross-section of the road: centre-line point and the heading's cosine and sine.
struct Section {
  double x, y, c, s;
};

inline Section section_at(const Road& road, double s) {
  const Pose2 p = road.pose(s);
  return {p.x, p.y, std::cos(p.heading), std::sin(p.heading)};
}

inline WorldPoint at(const Section& q, double lateral, double z = 0) {
  return {q.x - lateral * q.s, q.y + lateral * q.c, z};
}

// The next section boundary after s, on a grid anchored to the world (so textures do not crawl)
// that is finer near the eye: 1 m up to 32 m ahead, then 2, 4, 8 and 16 m.
inline double next_boundary(double s, double distance) {
  const double step = distance < 32 ? 1 : distance < 64 ? 2 : distance < 128 ? 4 : distance < 256 ? 8 : 16;
  return (std::floor(s / step + 1e-9) + 1) * step;
}

}  // namespace gd::sim
