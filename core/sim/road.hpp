// Road geometry: a three-lane highway whose centre line is defined by a curvature profile along its
// length (straights, clothoid transitions, arcs), sampled every metre. Coordinates: world x, y in
// metres with y to the right of x, headings in radians measured from +x towards +y, so that a
// positive curvature, heading change, lateral offset and steering angle all mean "to the right".
// The reference line is the centre of the middle lane; lateral offsets are measured from it.
#pragma once
#include <vector>

namespace gd::sim {

// The cross-section, in metres from the reference line (positive = right).
struct Lanes {
  static constexpr int count = 3;  // lane 0 left (passing lane), 1 middle, 2 right
  static constexpr double width = 3.7;
  static constexpr double edge = 1.5 * width;  // the outer edge lines, at +-5.55 m
  static constexpr double shoulder = 2.2;      // paved shoulder beyond each edge line
  static constexpr double line_width = 0.15;   // painted lines
  static double centre(int lane) { return (lane - 1) * width; }
  static int nearest(double lateral);  // clamped to 0..2
};

struct Pose2 {
  double x = 0, y = 0, heading = 0;
};

// Curvature (1/m) that changes linearly from k0 to k1 over `length` metres: a clothoid, or an arc
// or a straight when k0 == k1.
struct CurvatureSegment {
  double length = 0, k0 = 0, k1 = 0;
};

class Road {
 public:
  // Integrates the profile from s = 0; a straight lead-in covers s in [-lead_in, 0) so that views
  // from the start see road behind the camera too. Beyond the profile's end the road is straight.
  explicit Road(const std::vector<CurvatureSegment>& profile, double lead_in = 200);

  double start() const { return s0_; }
  double length() const { return s0_ + step_ * static_cast<double>(x_.size() - 1); }
  Pose2 pose(double s) const;  // centre-line pose (clamped to [start, length])
  double curvature(double s) const;
  // The world point at arc length s and lateral offset d.
  void point(double s, double lateral, double& x, double& y) const;

  struct Frenet {
    double s = 0, lateral = 0;
  };
  // Road coordinates of a world point, by Newton steps from `s_hint` (a nearby s, e.g. the last one).
  Frenet project(double x, double y, double s_hint) const;

 private:
  double s0_ = 0, step_ = 1.0;
  std::vector<double> x_, y_, heading_, curvature_;
  void index(double s, long& i, double& f) const;
};

}  // namespace gd::sim
