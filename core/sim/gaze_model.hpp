// The simulated eye tracker: where the driver looks, sampled at 60 Hz and projected into the
// driver-view image (x, y in [0, 1], origin top-left). The driver makes fixations (log-normal
// durations) joined by saccades whose durations follow the main sequence (21 ms + 2.2 ms per
// degree). Targets: the far point of the lane ~2 s ahead, or in a curve the tangent point of the
// lane's inner edge (so gaze leads the steering, as Land and Lee found); the lead car as it gets
// close; the target lane and the overtaken car during an overtake; other cars; occasionally a
// roadside object. During a fixation the eye pursues its target no faster than smooth pursuit at
// these speeds allows, and makes a new saccade when the target gets away. Samples carry slow
// fixational drift, tracker noise and a small calibration bias; blinks and tracker losses are
// invalid samples. Parameters and how they were matched to real driver gaze: docs/simulator.md.
#pragma once
#include <cstdint>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/sim/expert.hpp"
#include "core/sim/rng.hpp"
#include "core/sim/scenario.hpp"

namespace gd::sim {

enum class GazeTarget {
  far_point,
  tangent_point,
  near_road,
  lead_car,
  other_car,
  overtaken_car,
  target_lane,
  roadside
};
const char* to_string(GazeTarget t);

class GazeModel {
 public:
  explicit GazeModel(std::uint64_t seed);
  void reset();
  // One tracker sample of the driver looking at the scene as it is now (call at 60 Hz, e.g. from
  // Scenario::set_tick_observer). The sample's time is the scenario's time.
  void sample(const Scenario& sc, const DriverIntent& intent);

  const std::vector<GazeSample>& samples() const { return samples_; }
  std::vector<GazeSample> take_samples() { return std::move(samples_); }
  // Per-target share of samples so far (for reports and tests), indexed by GazeTarget.
  const std::vector<long>& target_counts() const { return target_counts_; }
  // Planned durations (s) of the fixations and saccades made so far.
  const std::vector<double>& fixation_durations() const { return fixation_durations_; }
  const std::vector<double>& saccade_durations() const { return saccade_durations_; }

  // The image point (normalised) of a target kind right now, when it exists and is in view.
  // Exposed for tests: the tangent point moves with the road.
  static bool tangent_point(const Scenario& sc, int lane, double& x, double& y);

 private:
  struct Target {
    GazeTarget kind = GazeTarget::far_point;
    int car_id = -1, lane = 1;
    double time_ahead = 2.0;        // far/near point look-ahead, s
    double wx = 0, wy = 0, wz = 0;  // roadside object (static)
    double dx = 0, dy = 0;          // landing error, normalised image units
  };

  Rng rng_;
  std::uint64_t seed_;
  std::vector<GazeSample> samples_;
  std::vector<long> target_counts_;
  std::vector<double> fixation_durations_, saccade_durations_;
  Target target_;
  bool has_target_ = false;
  double gx_ = 0.5, gy_ = 0.4;    // the eye's point of regard (before tracker noise)
  double ex_ = 0.5, ey_ = 0.4;    // the pursued point during a fixation (before drift)
  double sx0_ = 0.5, sy0_ = 0.4;  // saccade start
  double saccade_start_ = 0, fixation_start_ = 0, fixation_end_ = 0;
  double drift_x_ = 0, drift_y_ = 0, bias_x_ = 0, bias_y_ = 0, slip_x_ = 0, slip_y_ = 0;
  double next_blink_ = 0, blink_end_ = -1, next_loss_ = 0, loss_end_ = -1;
  long index_ = 0;
  std::vector<int> candidates_;

  // `kind` receives what was actually looked at (a tangent point falls back to the far point).
  bool locate(const Scenario& sc, const Target& t, double& x, double& y, GazeTarget* kind = nullptr) const;
  Target choose(const Scenario& sc, const DriverIntent& intent);
};

}  // namespace gd::sim
