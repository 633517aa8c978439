// The expert driver: lane keeping by pure pursuit towards a point on the planned path one second
// ahead, with small human-like wander and steering noise; overtaking (change to the left lane when
// the gap to a slower car ahead closes and that lane is free, pass, return) with the overtake
// button held from the start of the change out until the return begins; and recovery-from-drift
// episodes (the driver lets the car drift off the lane centre, then steers back), scheduled so that
// about `recovery_fraction` of the frames are flagged. It drives through the same step API as any
// other policy: decide(), then Scenario::set_cruise_speed() and Scenario::step() with the
// decision's speed and steering.
#pragma once
#include <cstdint>

#include "core/sim/rng.hpp"
#include "core/sim/scenario.hpp"

namespace gd::sim {

enum class Manoeuvre { keep_lane, change_out, pass, change_back };
enum class RecoveryPhase { none, drift, recover };
const char* to_string(Manoeuvre m);

// What the driver is doing and attending to; the gaze model reads it.
struct DriverIntent {
  Manoeuvre manoeuvre = Manoeuvre::keep_lane;
  int home_lane = 1;
  int target_lane = 1;    // the lane being driven in or changed to
  int overtaken_id = -1;  // the car being overtaken (-1 none)
  bool overtake_button = false;
  RecoveryPhase recovery = RecoveryPhase::none;
  int overtakes_started = 0, overtakes_completed = 0;
};

struct ExpertOptions {
  std::uint64_t seed = 1;
  double recovery_fraction = 0;  // share of frames in recovery episodes (0 = none)
  bool overtake = true;
  double lookahead_time = 1.0;   // s; pure-pursuit look-ahead = speed * this (10..45 m)
  double wander_sd = 0.12;       // m, slow lateral wander about the lane centre
  double steer_noise_sd = 0.03;  // deg, fast steering noise
};

struct ExpertDecision {
  double steering_deg = 0;  // the command to execute (Scenario::step)
  double label_deg = 0;     // what to record as the expert's steering (differs while drifting)
  bool overtake_button = false;
  bool recovery = false;
  double cruise_speed = 0;  // m/s for the car's cruise control: drivers speed up to pass
};

class ExpertDriver {
 public:
  explicit ExpertDriver(ExpertOptions options);
  // Starts a drive: the home lane is the current lane, the base cruise speed the scenario's.
  void reset(const Scenario& sc);
  // After someone else put the car back on the road (closed-loop evaluation's intervention): drops
  // any manoeuvre or recovery episode, keeps `home_lane`, and waits a few seconds before the next
  // overtake. The random streams go on (unlike reset), so the rest of the drive stays reproducible.
  void take_over(const Scenario& sc, int home_lane);
  // Decides the next frame's steering from the scenario's state; call once per frame, then step.
  ExpertDecision decide(const Scenario& sc);
  const DriverIntent& intent() const { return intent_; }
  long recovery_frames() const { return recovery_frames_; }

  // The pure-pursuit road-wheel angle (degrees) that steers the rear axle towards the point of
  // road coordinates (s_target, lateral_target). Public for tests and scripted policies.
  static double pure_pursuit(const Scenario& sc, double s_target, double lateral_target);

 private:
  ExpertOptions options_;
  Rng rng_;
  OuProcess wander_, steer_noise_;
  DriverIntent intent_;
  long frame_ = 0, recovery_frames_ = 0;
  double change_s0_ = 0, change_length_ = 100, change_from_ = 0, change_to_ = 0;
  double pass_margin_ = 10, cooldown_until_ = 0;
  double phase_start_ = 0, phase_length_ = 0, drift_offset_ = 0, base_cruise_ = 0;

  double planned_lateral(double s) const;
  void update_manoeuvre(const Scenario& sc);
  void update_recovery(const Scenario& sc);
  bool lane_free(const Scenario& sc, int lane, double behind, double ahead) const;
  void start_change(const Scenario& sc, double from, double to);
};

}  // namespace gd::sim
