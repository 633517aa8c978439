#include "core/sim/gaze_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/sim/scenery.hpp"
#include "core/sim/sim_math.hpp"

namespace gd::sim {

namespace {

// Parameters matched to real driver gaze under an I-VT filter (docs/simulator.md, "The gaze model").
// Planned fixations are shorter than the detected ones: consecutive fixations on the same target
// (a re-aimed tangent point) are often joined by a step too small for a 30 deg/s filter.
constexpr double kFixationMedian = 0.23, kFixationSigmaLog = 0.55, kFixationMin = 0.1, kFixationMax = 1.6;  // s
constexpr double kPursuitDegS = 12;                  // fastest smooth pursuit, well below the 30 deg/s of I-VT filters
constexpr double kCatchUpDeg = 1.0;                  // lag behind the pursued target that ends the fixation
constexpr double kRoadsideMaxDeg = 12;               // roadside glances go to objects within this of the view's centre
constexpr double kDriftDeg = 0.1, kDriftTime = 0.3;  // fixational drift: sd, correlation time (s)
// The spread (docs/simulator.md, "Spread"): real gaze in car coordinates reaches well below the
// far point (the near road), and a head-worn tracker's accuracy wanders as the glasses slip.
constexpr double kNearRoadShare = 0.24;                            // of lane-keeping fixations
constexpr double kNearRoadMin = 0.25, kNearRoadMax = 0.9;          // look-ahead of near-road fixations, s
constexpr double kSlipDegX = 0.3, kSlipDegY = 0.9, kSlipTime = 5;  // tracker slippage: sd per axis, correlation (s)
constexpr double kNoiseDeg = 0.08;                                 // tracker noise per sample and axis
constexpr double kBiasDeg = 0.3;                                   // calibration bias per drive and axis
constexpr double kBlinkInterval = 3.5, kBlinkMin = 0.1, kBlinkMax = 0.25;  // s: ~16 blinks a minute
constexpr double kLossInterval = 60, kLossMin = 0.15, kLossMax = 0.6;      // s
constexpr double kDropout = 0.004;                                         // single lost samples

bool in_view(double x, double y) { return x > 0.01 && x < 0.99 && y > 0.01 && y < 0.99; }

bool project_normalised(const Camera& cam, double wx, double wy, double wz, double& x, double& y) {
  const CamPoint p = cam.to_camera(wx, wy, wz);
  if (p.z < 2.0) return false;
  double u, v;
  cam.image_of(p, u, v);
  x = u / cam.width();
  y = v / cam.height();
  return in_view(x, y);
}

}  // namespace

const char* to_string(GazeTarget t) {
  switch (t) {
    case GazeTarget::far_point:
      return "far_point";
    case GazeTarget::tangent_point:
      return "tangent_point";
    case GazeTarget::near_road:
      return "near_road";
    case GazeTarget::lead_car:
      return "lead_car";
    case GazeTarget::other_car:
      return "other_car";
    case GazeTarget::overtaken_car:
      return "overtaken_car";
    case GazeTarget::target_lane:
      return "target_lane";
    case GazeTarget::roadside:
      return "roadside";
  }
  return "far_point";
}

GazeModel::GazeModel(std::uint64_t seed) : rng_(seed), seed_(seed) { reset(); }

void GazeModel::reset() {
  rng_ = Rng(seed_);
  samples_.clear();
  target_counts_.assign(8, 0);
  fixation_durations_.clear();
  saccade_durations_.clear();
  has_target_ = false;
  index_ = 0;
  gx_ = ex_ = 0.5;
  gy_ = ey_ = 0.4;
  drift_x_ = drift_y_ = 0;
  slip_x_ = slip_y_ = 0;
  blink_end_ = loss_end_ = -1;
}

bool GazeModel::tangent_point(const Scenario& sc, int lane, double& x, double& y) {
  const Camera& cam = sc.camera();
  const Road& road = sc.road();
  const double s0 = sc.ego_s();
  double best_d = std::numeric_limits<double>::infinity(), best_x = 0, best_y = 0;
  for (int side = -1; side <= 1; side += 2) {
    const double edge = Lanes::centre(lane) + side * 0.5 * Lanes::width;
    double min_bearing = std::numeric_limits<double>::infinity(), at = -1, last = 0;
    for (double d = 6; d <= 150; d += 2) {
      double wx, wy;
      road.point(s0 + d, edge, wx, wy);
      const CamPoint p = cam.to_camera(wx, wy, 0);
      if (p.z < 1.0) continue;
      const double bearing = side * std::atan2(p.x, p.z);
      if (bearing < min_bearing) {
        min_bearing = bearing;
        at = d;
      }
      last = bearing;
    }
    // A real extremum: inside the range and clearly below the bearing at the far end.
    if (at < 0 || at > 140 || last - min_bearing < 0.004) continue;
    if (at < best_d) {
      double wx, wy;
      road.point(s0 + at, edge, wx, wy);
      double px, py;
      if (!project_normalised(cam, wx, wy, 0, px, py)) continue;
      best_d = at;
      best_x = px;
      best_y = py;
    }
  }
  if (!std::isfinite(best_d)) return false;
  x = best_x;
  y = best_y;
  return true;
}

bool GazeModel::locate(const Scenario& sc, const Target& t, double& x, double& y, GazeTarget* kind) const {
  const Camera& cam = sc.camera();
  bool ok = false;
  if (kind) *kind = t.kind;
  switch (t.kind) {
    case GazeTarget::tangent_point:
      ok = tangent_point(sc, t.lane, x, y);
      if (ok) break;
      if (kind) *kind = GazeTarget::far_point;
      [[fallthrough]];
    case GazeTarget::far_point:
    case GazeTarget::near_road:
    case GazeTarget::target_lane: {
      const double ahead = std::max(t.kind == GazeTarget::near_road ? 6.0 : 18.0, sc.ego().speed * t.time_ahead);
      double wx, wy;
      sc.road().point(sc.ego_s() + ahead, Lanes::centre(t.lane), wx, wy);
      ok = project_normalised(cam, wx, wy, 0, x, y);
      break;
    }
    case GazeTarget::lead_car:
    case GazeTarget::other_car:
    case GazeTarget::overtaken_car: {
      const Car* c = sc.traffic().find(t.car_id);
      if (!c) return false;
      double wx, wy;
      sc.road().point(c->s - 0.5 * c->length, c->lateral, wx, wy);
      ok = project_normalised(cam, wx, wy, 0.55 * c->height, x, y);
      break;
    }
    case GazeTarget::roadside:
      ok = project_normalised(cam, t.wx, t.wy, t.wz, x, y);
      break;
  }
  if (!ok) return false;
  x += t.dx;
  y += t.dy;
  return true;
}

GazeModel::Target GazeModel::choose(const Scenario& sc, const DriverIntent& intent) {
  const EgoStatus& st = sc.status();
  const double v = sc.ego().speed;
  const int lane = st.lane;
  // Candidate cars in view: the lead, the overtaken car, and others ahead.
  const Car* lead = st.lead_id >= 0 ? sc.traffic().find(st.lead_id) : nullptr;
  const bool lead_close = lead && st.lead_gap < std::max(35.0, 2.4 * v);
  const bool lead_seen = lead && st.lead_gap < 140;
  const Car* overtaken = intent.overtaken_id >= 0 ? sc.traffic().find(intent.overtaken_id) : nullptr;
  candidates_.clear();
  for (const Car& c : sc.traffic().cars()) {
    if (c.id == st.lead_id || c.id == intent.overtaken_id) continue;
    const double d = c.s - sc.ego_s();
    if (d > 12 && d < 150) candidates_.push_back(c.id);
  }
  double w[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  const auto idx = [](GazeTarget t) { return static_cast<int>(t); };
  switch (intent.manoeuvre) {
    case Manoeuvre::keep_lane:
      w[idx(GazeTarget::tangent_point)] = 0.70;
      w[idx(GazeTarget::near_road)] = kNearRoadShare;
      w[idx(GazeTarget::lead_car)] = lead_close ? 0.45 : lead_seen ? 0.08 : 0;
      w[idx(GazeTarget::other_car)] = candidates_.empty() ? 0 : 0.05;
      w[idx(GazeTarget::roadside)] = 0.06;
      break;
    case Manoeuvre::change_out:
      w[idx(GazeTarget::target_lane)] = 0.42;
      w[idx(GazeTarget::overtaken_car)] = overtaken ? 0.28 : 0;
      w[idx(GazeTarget::tangent_point)] = 0.25;
      w[idx(GazeTarget::other_car)] = candidates_.empty() ? 0 : 0.04;
      w[idx(GazeTarget::roadside)] = 0.01;
      break;
    case Manoeuvre::pass:
      w[idx(GazeTarget::tangent_point)] = 0.42;
      w[idx(GazeTarget::overtaken_car)] = overtaken ? 0.22 : 0;
      w[idx(GazeTarget::target_lane)] = 0.22;  // the lane to return to
      w[idx(GazeTarget::other_car)] = candidates_.empty() ? 0 : 0.08;
      w[idx(GazeTarget::roadside)] = 0.03;
      break;
    case Manoeuvre::change_back:
      w[idx(GazeTarget::target_lane)] = 0.5;
      w[idx(GazeTarget::tangent_point)] = 0.36;
      w[idx(GazeTarget::other_car)] = candidates_.empty() ? 0 : 0.1;
      break;
  }
  if (intent.recovery == RecoveryPhase::drift) w[idx(GazeTarget::roadside)] += 0.6;  // distracted
  double total = 0;
  for (double x : w) total += x;
  double pick = rng_.uniform(0, total);
  int k = 0;
  while (k < 7 && pick >= w[k]) pick -= w[k++];
  Target t;
  t.kind = static_cast<GazeTarget>(k);
  t.lane = lane;
  t.time_ahead = rng_.uniform(1.5, 2.6);
  switch (t.kind) {
    case GazeTarget::near_road:
      t.time_ahead = rng_.uniform(kNearRoadMin, kNearRoadMax);
      break;
    case GazeTarget::target_lane:
      t.lane = intent.manoeuvre == Manoeuvre::pass ? intent.home_lane : intent.target_lane;
      t.time_ahead = rng_.uniform(1.2, 2.2);
      break;
    case GazeTarget::lead_car:
      t.car_id = lead ? lead->id : -1;
      break;
    case GazeTarget::overtaken_car:
      t.car_id = overtaken ? overtaken->id : -1;
      break;
    case GazeTarget::other_car:
      t.car_id =
          candidates_.empty()
              ? -1
              : candidates_[static_cast<std::size_t>(rng_.uniform_int(0, static_cast<int>(candidates_.size()) - 1))];
      break;
    case GazeTarget::roadside: {
      std::vector<SceneryObject> objects;
      scenery_between(sc.track(), sc.ego_s() + 25, sc.ego_s() + 160, objects);
      double wsum = 0;
      std::vector<double> weights;
      const Camera& cam = sc.camera();
      for (const SceneryObject& o : objects) {
        double x, y;
        // Far-off-axis objects would take a head turn, which the car-fixed view does not record
        // as such; drivers glance at what is near their line of sight.
        const bool ok = o.kind != ObjectKind::field && o.s > sc.ego_s() + 25 &&
                        project_normalised(cam, o.x, o.y, scenery_focus_height(o), x, y) &&
                        std::abs(x - 0.5) * cam.width() * cam.degrees_per_pixel() < kRoadsideMaxDeg;
        const double wt = ok ? (o.kind == ObjectKind::sign ? 5.0 : o.kind == ObjectKind::building ? 2.0 : 1.0) : 0.0;
        weights.push_back(wt);
        wsum += wt;
      }
      if (wsum <= 0) {
        t.kind = GazeTarget::tangent_point;
        break;
      }
      double r = rng_.uniform(0, wsum);
      std::size_t i = 0;
      while (i + 1 < weights.size() && r >= weights[i]) r -= weights[i++];
      t.wx = objects[i].x;
      t.wy = objects[i].y;
      // A glance lands somewhere on the object's upper part (a sign's panel, a crown, a facade),
      // not always on one point.
      t.wz = objects[i].kind == ObjectKind::sign ? scenery_focus_height(objects[i])
                                                 : rng_.uniform(0.3, 0.95) * objects[i].height;
      break;
    }
    default:
      break;
  }
  // Where the eye lands relative to the target: N(0, 0.35 deg).
  const Camera& cam = sc.camera();
  const double px = 0.35 / cam.degrees_per_pixel();
  t.dx = rng_.normal(0, px) / cam.width();
  t.dy = rng_.normal(0, px) / cam.height();
  return t;
}

void GazeModel::sample(const Scenario& sc, const DriverIntent& intent) {
  const double t = sc.time();
  const Camera& cam = sc.camera();
  const double deg_px = 1.0 / cam.degrees_per_pixel();                       // pixels per degree
  const double deg_x = deg_px / cam.width(), deg_y = deg_px / cam.height();  // one degree, normalised
  if (index_ == 0) {
    next_blink_ = rng_.exponential(kBlinkInterval);
    next_loss_ = rng_.exponential(kLossInterval);
    bias_x_ = rng_.normal(0, kBiasDeg) * deg_x;
    bias_y_ = rng_.normal(0, kBiasDeg) * deg_y;
    slip_x_ = rng_.normal(0, kSlipDegX) * deg_x;  // already wandering when the drive starts
    slip_y_ = rng_.normal(0, kSlipDegY) * deg_y;
  }
  if (t >= next_blink_) {
    blink_end_ = t + rng_.uniform(kBlinkMin, kBlinkMax);
    next_blink_ = blink_end_ + rng_.exponential(kBlinkInterval);
  }
  if (t >= next_loss_) {
    loss_end_ = t + rng_.uniform(kLossMin, kLossMax);
    next_loss_ = loss_end_ + rng_.exponential(kLossInterval);
  }
  double px = gx_, py = gy_;
  GazeTarget looked_at = target_.kind;
  bool located = has_target_ && locate(sc, target_, px, py, &looked_at);
  // The target got away from the pursuing eye (a fast roadside object, the tangent point jumping
  // to the far point at a curve's end): the fixation ends and a saccade goes to the next target.
  const bool escaped =
      located && t >= fixation_start_ && std::hypot((px - ex_) / deg_x, (py - ey_) / deg_y) > kCatchUpDeg;
  if (!located || escaped || t >= fixation_end_) {
    target_ = choose(sc, intent);
    if (!locate(sc, target_, px, py, &looked_at)) {
      target_.kind = looked_at = GazeTarget::far_point;
      target_.lane = sc.status().lane;
      target_.car_id = -1;
      if (!locate(sc, target_, px, py)) {
        px = gx_;
        py = gy_;
      }
    }
    has_target_ = true;
    const double amplitude = std::hypot((px - gx_) / deg_x, (py - gy_) / deg_y);
    const double duration = std::min(0.15, 0.021 + 0.0022 * amplitude);
    sx0_ = gx_;
    sy0_ = gy_;
    saccade_start_ = t;
    fixation_start_ = t + duration;
    fixation_end_ = fixation_start_ +
                    std::clamp(rng_.lognormal_median(kFixationMedian, kFixationSigmaLog), kFixationMin, kFixationMax);
    saccade_durations_.push_back(duration);
    fixation_durations_.push_back(fixation_end_ - fixation_start_);
  }
  if (t < fixation_start_) {
    const double u = minimum_jerk((t - saccade_start_) / std::max(1e-6, fixation_start_ - saccade_start_));
    gx_ = sx0_ + (px - sx0_) * u;
    gy_ = sy0_ + (py - sy0_) * u;
    ex_ = px;  // the saccade lands on the target where it is then
    ey_ = py;
  } else {
    // Smooth pursuit: the eye follows the target, at most kPursuitDegS.
    const double lag = std::hypot((px - ex_) / deg_x, (py - ey_) / deg_y);
    const double step = kPursuitDegS / 60.0;
    const double k = lag > step ? step / lag : 1.0;
    ex_ += (px - ex_) * k;
    ey_ += (py - ey_) * k;
    // Fixational drift: a slow, bounded random walk (sd kDriftDeg, correlation time kDriftTime).
    const double a = std::exp(-1.0 / (60.0 * kDriftTime)), innovation = kDriftDeg * std::sqrt(1 - a * a);
    drift_x_ = a * drift_x_ + rng_.normal(0, innovation) * deg_x;
    drift_y_ = a * drift_y_ + rng_.normal(0, innovation) * deg_y;
    gx_ = ex_ + drift_x_;
    gy_ = ey_ + drift_y_;
  }
  ++target_counts_[static_cast<std::size_t>(looked_at)];
  // Slippage of the tracker: a slow AR(1) error on top of the per-drive bias.
  const double sa = std::exp(-1.0 / (60.0 * kSlipTime)), sq = std::sqrt(1 - sa * sa);
  slip_x_ = sa * slip_x_ + rng_.normal(0, kSlipDegX * sq) * deg_x;
  slip_y_ = sa * slip_y_ + rng_.normal(0, kSlipDegY * sq) * deg_y;
  const double x = gx_ + bias_x_ + slip_x_ + rng_.normal(0, kNoiseDeg) * deg_x;
  const double y = gy_ + bias_y_ + slip_y_ + rng_.normal(0, kNoiseDeg) * deg_y;
  const bool dropped = rng_.chance(kDropout);
  GazeSample g;
  g.t = t;
  g.valid = t >= blink_end_ && t >= loss_end_ && !dropped && x >= 0 && x <= 1 && y >= 0 && y <= 1;
  g.x = g.valid ? static_cast<float>(x) : std::numeric_limits<float>::quiet_NaN();
  g.y = g.valid ? static_cast<float>(y) : std::numeric_limits<float>::quiet_NaN();
  samples_.push_back(g);
  ++index_;
}

}  // namespace gd::sim
