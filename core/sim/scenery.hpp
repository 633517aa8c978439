// Roadside scenery: the objects beside the road (trees, bushes, rocks, poles, street lights, signs,
// buildings, fields), generated per 40 m chunk and side from the track's seed. Generation is
// stateless (the same chunk always yields the same objects, in the same order), so the renderer
// and the gaze model can ask for any stretch of road at any time without shared caches.
#pragma once
#include <cstdint>
#include <vector>

#include "core/sim/track.hpp"

namespace gd::sim {

struct SceneryObject {
  ObjectKind kind = ObjectKind::tree;
  std::uint64_t id = 0;                     // stable across calls (chunk, side, spec, index)
  double s = 0, lateral = 0;                // road coordinates of the object's centre (lateral signed, + right)
  double x = 0, y = 0;                      // world position of the centre on the ground
  double heading = 0;                       // the road's heading at s (signs and buildings face the road)
  double size = 1;                          // kind-specific: crown radius, rock/bush radius, pole height, ...
  double width = 1, depth = 1, height = 1;  // extents along the road, across it, and up (m)
  int tone = 80;                            // base gray before lighting and haze
  std::uint32_t variant = 0;                // random bits for shape details
  int side = 1;                             // -1 left of the road, +1 right
};

constexpr double scenery_chunk = 40.0;
// Lateral positions of the continuous roadside features (m from the outer edge line).
constexpr double guard_rail_offset = Lanes::shoulder + 0.45;
constexpr double wall_offset = Lanes::shoulder + 1.6;
constexpr double median_offset = 0.9;

// Fills `out` (cleared first) with the objects of every chunk overlapping [s0, s1], in a fixed order.
void scenery_between(const Track& track, double s0, double s1, std::vector<SceneryObject>& out);

// The height (m) of the point a driver would look at on an object (e.g. a sign's board centre).
double scenery_focus_height(const SceneryObject& o);

}  // namespace gd::sim
