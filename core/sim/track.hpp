// A built track: its style, the road integrated from a curvature profile drawn with the track's own
// seed, and its skyline (elevation of the far silhouettes against world azimuth). Immutable after
// construction, so several scenarios (or threads) can share one.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "core/sim/road.hpp"
#include "core/sim/track_style.hpp"

namespace gd::sim {

// A skyline layer as a closed polyline over azimuth [0, 2 pi): (azimuth, elevation) in radians,
// azimuth increasing; equal azimuths make vertical edges (buildings).
struct SkylineProfile {
  SkylineLayer style;
  std::vector<double> azimuth, elevation;
};

struct Cloud {
  double azimuth, elevation, width, height;  // radians
  int tone;
};

class Track {
 public:
  // `length`: metres of road to build (the profile is drawn in order from the seed, so a longer
  // track starts with the same road as a shorter one).
  Track(const TrackStyle& style, double length);
  static std::shared_ptr<const Track> make(const std::string& name, double length);

  const TrackStyle& style() const { return style_; }
  const Road& road() const { return road_; }
  const std::vector<CurvatureSegment>& profile() const { return profile_; }
  const std::vector<SkylineProfile>& skyline() const { return skyline_; }
  const std::vector<Cloud>& clouds() const { return clouds_; }
  // Continuous roadside features, decided per 200 m zone and side (-1 left, +1 right).
  bool guard_rail_at(double s, int side) const;
  bool wall_at(double s, int side) const;

 private:
  TrackStyle style_;
  std::vector<CurvatureSegment> profile_;
  Road road_;
  std::vector<SkylineProfile> skyline_;
  std::vector<Cloud> clouds_;
};

// The curvature profile of a style: first straight, then curves (clothoid in, arc, clothoid out)
// separated by straights or, with reverse_probability, directly reversing (S-bends).
std::vector<CurvatureSegment> make_profile(const TrackStyle& style, double length);

}  // namespace gd::sim
