#include "core/sim/expert.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/sim_math.hpp"

namespace gd::sim {

const char* to_string(Manoeuvre m) {
  switch (m) {
    case Manoeuvre::keep_lane:
      return "keep_lane";
    case Manoeuvre::change_out:
      return "change_out";
    case Manoeuvre::pass:
      return "pass";
    case Manoeuvre::change_back:
      return "change_back";
  }
  return "keep_lane";
}

ExpertDriver::ExpertDriver(ExpertOptions options)
    : options_(options),
      rng_(options.seed),
      wander_(options.wander_sd, 5.0),
      steer_noise_(options.steer_noise_sd, 0.4) {}

void ExpertDriver::reset(const Scenario& sc) {
  rng_ = Rng(options_.seed);
  wander_.reset();
  steer_noise_.reset();
  intent_ = {};
  intent_.home_lane = intent_.target_lane = sc.status().lane;
  frame_ = 0;
  recovery_frames_ = 0;
  cooldown_until_ = 0;
  base_cruise_ = sc.cruise_speed();
}

void ExpertDriver::take_over(const Scenario& sc, int home_lane) {
  intent_.manoeuvre = Manoeuvre::keep_lane;
  intent_.home_lane = intent_.target_lane = home_lane;
  intent_.overtaken_id = -1;
  intent_.overtake_button = false;
  intent_.recovery = RecoveryPhase::none;
  cooldown_until_ = sc.time() + 3.0;
}

double ExpertDriver::pure_pursuit(const Scenario& sc, double s_target, double lateral_target) {
  const VehicleState& ego = sc.ego();
  double tx, ty;
  sc.road().point(s_target, lateral_target, tx, ty);
  const double dx = tx - ego.x, dy = ty - ego.y;
  const double fwd = dx * std::cos(ego.heading) + dy * std::sin(ego.heading);
  const double right = -dx * std::sin(ego.heading) + dy * std::cos(ego.heading);
  const double ld = std::max(1.0, std::hypot(fwd, right));
  const double alpha = std::atan2(right, fwd);
  return std::atan(2.0 * sc.ego_spec().wheelbase * std::sin(alpha) / ld) / deg;
}

double ExpertDriver::planned_lateral(double s) const {
  switch (intent_.manoeuvre) {
    case Manoeuvre::change_out:
    case Manoeuvre::change_back:
      return change_from_ + (change_to_ - change_from_) * minimum_jerk((s - change_s0_) / change_length_);
    case Manoeuvre::pass:
    case Manoeuvre::keep_lane:
      return Lanes::centre(intent_.target_lane);
  }
  return 0;
}

bool ExpertDriver::lane_free(const Scenario& sc, int lane, double behind, double ahead) const {
  const double s = sc.ego_s();
  for (const Car& c : sc.traffic().cars()) {
    if (std::fabs(c.lateral - Lanes::centre(lane)) > 1.5) continue;
    const double rear = c.s - 0.5 * c.length, front = c.s + 0.5 * c.length;
    if (front > s - behind && rear < s + ahead) return false;
  }
  return true;
}

void ExpertDriver::start_change(const Scenario& sc, double from, double to) {
  change_s0_ = sc.ego_s();
  change_length_ = std::max(40.0, sc.ego().speed * rng_.uniform(3.6, 5.0));
  change_from_ = from;
  change_to_ = to;
}

void ExpertDriver::update_manoeuvre(const Scenario& sc) {
  const double s = sc.ego_s(), v = sc.ego().speed, t = sc.time();
  const int home = intent_.home_lane;
  switch (intent_.manoeuvre) {
    case Manoeuvre::keep_lane: {
      if (!options_.overtake || home == 0 || t < cooldown_until_ || intent_.recovery != RecoveryPhase::none) break;
      // The slower car ahead in the home lane.
      const Car* lead = nullptr;
      for (const Car& c : sc.traffic().cars())
        if (c.lane == home && c.s > s && (!lead || c.s < lead->s)) lead = &c;
      if (!lead) break;
      const double gap = lead->s - s - 0.5 * (lead->length + sc.ego_spec().length);
      const double closing = v - lead->speed;
      if (lead->desired_speed > base_cruise_ - 1.0) break;
      // Before the cruise control would start braking (its set gap is 7 m + 1.2 s), and also when
      // already stuck behind the car at that gap.
      if (gap > 15.0 + 1.2 * v + 3.0 * std::max(0.0, closing)) break;
      const int target = home - 1;
      if (!lane_free(sc, target, 25, std::max(80.0, gap + 40))) break;
      intent_.manoeuvre = Manoeuvre::change_out;
      intent_.target_lane = target;
      intent_.overtaken_id = lead->id;
      intent_.overtake_button = true;
      ++intent_.overtakes_started;
      pass_margin_ = rng_.uniform(6, 12);
      start_change(sc, Lanes::centre(home), Lanes::centre(target));
      break;
    }
    case Manoeuvre::change_out:
      if (s >= change_s0_ + change_length_) intent_.manoeuvre = Manoeuvre::pass;
      break;
    case Manoeuvre::pass: {
      if (intent_.recovery != RecoveryPhase::none) break;  // back in the passing lane first
      const Car* passed = sc.traffic().find(intent_.overtaken_id);
      const double back_gap = passed ? s - passed->s - 0.5 * (passed->length + sc.ego_spec().length) : 1e9;
      if (back_gap < pass_margin_) break;
      // Another slow car close ahead in the home lane: pass it too before returning.
      const double ahead = std::max(45.0, 2.6 * v);
      for (const Car& c : sc.traffic().cars())
        if (c.lane == home && c.s > s && c.s - s < ahead + 20) {
          intent_.overtaken_id = c.id;
          return;
        }
      if (!lane_free(sc, home, 12, ahead)) break;
      // The button goes up as the return begins: coming back is lane following towards the home
      // lane, and when to come back depends on the car behind, which the camera cannot see.
      intent_.manoeuvre = Manoeuvre::change_back;
      intent_.overtake_button = false;
      start_change(sc, Lanes::centre(intent_.target_lane), Lanes::centre(home));
      intent_.target_lane = home;
      break;
    }
    case Manoeuvre::change_back:
      if (s >= change_s0_ + change_length_) {
        intent_.manoeuvre = Manoeuvre::keep_lane;
        intent_.overtaken_id = -1;
        ++intent_.overtakes_completed;
        cooldown_until_ = t + rng_.uniform(2.0, 4.0);
      }
      break;
  }
}

void ExpertDriver::update_recovery(const Scenario& sc) {
  const double t = sc.time(), fps = sc.config().fps;
  const EgoStatus& st = sc.status();
  switch (intent_.recovery) {
    case RecoveryPhase::none: {
      // Drifts happen while keeping the lane and while passing (in the passing lane), so that both
      // networks see their lane's way back.
      const bool steady = intent_.manoeuvre == Manoeuvre::keep_lane || intent_.manoeuvre == Manoeuvre::pass;
      if (options_.recovery_fraction <= 0 || !steady || t < cooldown_until_) break;
      if (std::fabs(st.lane_offset) > 0.4) break;
      // Start an episode when the flagged share has fallen behind the target by half an episode.
      const double expected = 4.0 * fps;
      const double deficit =
          options_.recovery_fraction * static_cast<double>(frame_ + 1) - static_cast<double>(recovery_frames_);
      if (deficit < 0.5 * expected || !rng_.chance(0.2)) break;
      // Drift to the side whose neighbouring lane is clear (and stays on the road).
      int side = rng_.chance(0.5) ? 1 : -1;
      const int lane = intent_.target_lane;
      auto side_ok = [&](int sd) {
        const int other = lane + sd;
        if (other < 0 || other >= Lanes::count) return true;  // towards the edge line: offset is capped below
        return lane_free(sc, other, 25, 40);
      };
      if (!side_ok(side)) side = -side;
      if (!side_ok(side)) break;
      double offset = rng_.uniform(0.9, 1.4);
      // Towards an edge line, stay 0.35 m inside it.
      const double edge_room = Lanes::edge - 0.5 * sc.ego_spec().width - 0.35 - std::fabs(Lanes::centre(lane));
      if (lane + side < 0 || lane + side >= Lanes::count) offset = std::min(offset, edge_room);
      drift_offset_ = side * offset;
      intent_.recovery = RecoveryPhase::drift;
      phase_start_ = t;
      phase_length_ = rng_.uniform(1.2, 2.2);
      break;
    }
    case RecoveryPhase::drift:
      if (t >= phase_start_ + phase_length_) {
        intent_.recovery = RecoveryPhase::recover;
        phase_start_ = t;
      }
      break;
    case RecoveryPhase::recover:
      if ((t > phase_start_ + 1.0 && std::fabs(st.lane_offset) < 0.2 && std::fabs(st.heading_error_deg) < 0.4) ||
          t > phase_start_ + 5.0) {
        intent_.recovery = RecoveryPhase::none;
        cooldown_until_ = t + rng_.uniform(1.0, 3.0);
      }
      break;
  }
}

ExpertDecision ExpertDriver::decide(const Scenario& sc) {
  const double dt = sc.frame_period();
  update_recovery(sc);
  update_manoeuvre(sc);
  wander_.step(rng_, dt);
  steer_noise_.step(rng_, dt);
  const double v = sc.ego().speed;
  const double rear_s = sc.ego_s() - sc.ego_spec().centre_offset();
  const double ld = std::clamp(v * options_.lookahead_time, 10.0, 45.0);
  const double s_target = rear_s + ld;
  const double lateral = planned_lateral(s_target) + wander_.value();
  const double expert = pure_pursuit(sc, s_target, lateral) + steer_noise_.value();
  ExpertDecision d;
  d.label_deg = expert;
  d.steering_deg = expert;
  if (intent_.recovery == RecoveryPhase::drift) {
    // The distracted driver drifts: steer towards an offset point, briskly; the label stays what the
    // attentive expert would do in this state.
    const double ld_drift = std::clamp(0.7 * v, 10.0, 30.0);
    d.steering_deg =
        pure_pursuit(sc, rear_s + ld_drift, Lanes::centre(intent_.target_lane) + drift_offset_) + steer_noise_.value();
  }
  d.overtake_button = intent_.overtake_button;
  const bool passing = intent_.manoeuvre == Manoeuvre::change_out || intent_.manoeuvre == Manoeuvre::pass;
  d.cruise_speed = passing ? 1.1 * base_cruise_ : base_cruise_;
  d.recovery = intent_.recovery != RecoveryPhase::none;
  if (d.recovery) ++recovery_frames_;
  ++frame_;
  return d;
}

}  // namespace gd::sim
