#include "core/sim/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "core/sim/renderer.hpp"
#include "core/sim/sim_math.hpp"
#include "core/util/format.hpp"
#include "core/util/problem.hpp"

namespace gd::sim {

namespace {

double wrap_angle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace

int ticks_for_rate(double rate, const char* field) {
  const double ticks = Scenario::tick_rate / rate;
  const long rounded = std::lround(ticks);
  if (!(rate > 0) || rounded < 1 || std::fabs(ticks - static_cast<double>(rounded)) > 1e-9 * ticks)
    throw InputError("", 0, field,
                     "expected a rate that divides " + std::to_string(Scenario::tick_rate) +
                         " (e.g. 10, 12, 15, 20, 24, 25, 30, 40, 50, 60), found " + shortest(rate));
  return static_cast<int>(rounded);
}

namespace {

double cruise_of(const ScenarioConfig& c, const Track& t) {
  return c.cruise_speed > 0 ? c.cruise_speed : t.style().cruise_speed;
}

}  // namespace

const char* to_string(Infraction i) {
  switch (i) {
    case Infraction::none:
      return "none";
    case Infraction::off_road:
      return "off_road";
    case Infraction::collision:
      return "collision";
  }
  return "none";
}

Scenario::Scenario(ScenarioConfig config) : Scenario(config, Track::make(config.track, config.road_length)) {}

Scenario::Scenario(ScenarioConfig config, std::shared_ptr<const Track> track)
    : config_(std::move(config)),
      track_(std::move(track)),
      traffic_(config_.traffic, config_.seed ^ 0x7aff1c5eedull, cruise_of(config_, *track_)),
      camera_(std::max(16, config_.width), std::max(8, config_.height), config_.camera) {
  if (config_.width < 16 || config_.height < 8 || config_.width > 4096 || config_.height > 4096)
    throw InputError("", 0, "size",
                     "expected a view of 16x8 to 4096x4096 pixels, found " + std::to_string(config_.width) + "x" +
                         std::to_string(config_.height));
  if (config_.lane < 0 || config_.lane >= Lanes::count)
    throw InputError("", 0, "lane", "expected a start lane 0, 1 or 2, found " + std::to_string(config_.lane));
  ticks_per_frame_ = ticks_for_rate(config_.fps, "fps");
  cruise_ = cruise_of(config_, *track_);
  renderer_ = std::make_unique<Renderer>(*track_, config_.width, config_.height, config_.camera);
  reset();
}

Scenario::~Scenario() = default;

void Scenario::reset() {
  tick_ = 0;
  cruise_ = cruise_of(config_, *track_);
  const Road& road = track_->road();
  start_s_ = config_.start_s;
  const double rear_s = start_s_ - spec_.centre_offset();
  const double lateral = Lanes::centre(config_.lane);
  ego_ = {};
  road.point(rear_s, lateral, ego_.x, ego_.y);
  ego_.heading = road.pose(rear_s).heading;
  ego_.speed = cruise_;
  const double k = road.curvature(start_s_);
  ego_.steer = std::atan(spec_.wheelbase * k);
  steer_command_ = ego_.steer;
  ego_s_ = start_s_;
  ego_lateral_ = lateral;
  traffic_.reset(start_s_, config_.lane);
  camera_.set_pose(ego_.x, ego_.y, ego_.heading);
  status_ = {};
  status_.odometer = 0;
  was_on_road_ = true;
  was_colliding_ = false;
  update_status(false);
}

void Scenario::set_tick_observer(double rate_hz, std::function<void(const Scenario&)> fn) {
  observer_every_ = ticks_for_rate(rate_hz, "observer rate");
  observer_ = std::move(fn);
}

void Scenario::find_lead(int& id, double& gap, double& closing) const {
  id = -1;
  gap = 1e9;
  closing = 0;
  for (const Car& c : traffic_.cars()) {
    if (c.s <= ego_s_) continue;
    if (std::fabs(c.lateral - ego_lateral_) > 0.5 * (c.width + spec_.width) + 0.4) continue;
    const double g = c.s - ego_s_ - 0.5 * (c.length + spec_.length);
    if (g < gap) {
      gap = g;
      id = c.id;
      closing = ego_.speed - c.speed;
    }
  }
}

void Scenario::physics_tick(double dt) {
  int lead;
  double gap, closing;
  find_lead(lead, gap, closing);
  // Cruise control with a constant time gap: the speed that closes the gap to its set point in
  // about 2.5 s, never above the cruise speed; gentle acceleration, firm braking when needed.
  double v_set = cruise_;
  if (lead >= 0) {
    const double lead_speed = ego_.speed - closing;
    const double set_gap = 7.0 + 1.2 * ego_.speed;
    v_set = std::min(v_set, std::max(0.0, lead_speed + (gap - set_gap) / 2.5));
  }
  const double accel = std::clamp(0.8 * (v_set - ego_.speed), -6.0, 1.0);
  const double x0 = ego_.x, y0 = ego_.y;
  bicycle_step(ego_, spec_, steer_command_, accel, dt);
  status_.odometer += std::hypot(ego_.x - x0, ego_.y - y0);
  const double off = spec_.centre_offset();
  const auto fr =
      track_->road().project(ego_.x + off * std::cos(ego_.heading), ego_.y + off * std::sin(ego_.heading), ego_s_);
  ego_s_ = fr.s;
  ego_lateral_ = fr.lateral;
  traffic_.update(dt, ego_s_, ego_lateral_, ego_.speed);
  camera_.set_pose(ego_.x, ego_.y, ego_.heading);
}

const EgoStatus& Scenario::step(double steering_deg) {
  steer_command_ = (std::isfinite(steering_deg) ? steering_deg : 0.0) * deg;
  const double dt = 1.0 / tick_rate;
  status_.infraction = Infraction::none;
  for (int k = 0; k < ticks_per_frame_; ++k) {
    if (observer_ && tick_ % observer_every_ == 0) observer_(*this);
    physics_tick(dt);
    ++tick_;
    update_status(true);
  }
  return status_;
}

void Scenario::update_status(bool count_infractions) {
  EgoStatus& st = status_;
  const Road& road = track_->road();
  st.t = time();
  st.s = ego_s_;
  st.distance = ego_s_ - start_s_;
  st.speed = ego_.speed;
  st.steering_deg = ego_.steer / deg;
  st.lateral = ego_lateral_;
  st.lane = Lanes::nearest(ego_lateral_);
  st.lane_offset = ego_lateral_ - Lanes::centre(st.lane);
  const double he = wrap_angle(ego_.heading - road.pose(ego_s_).heading);
  st.heading_error_deg = he / deg;
  const double reach = 0.5 * spec_.width * std::fabs(std::cos(he)) + 0.5 * spec_.length * std::fabs(std::sin(he));
  st.on_road = std::fabs(ego_lateral_) + reach <= Lanes::edge + 0.5 * Lanes::line_width;
  // Collision: the body against every car near enough to touch.
  const double off = spec_.centre_offset();
  const OrientedBox me{ego_.x + off * std::cos(ego_.heading), ego_.y + off * std::sin(ego_.heading), ego_.heading,
                       0.5 * spec_.length, 0.5 * spec_.width};
  st.collision = false;
  for (const Car& c : traffic_.cars()) {
    if (std::fabs(c.s - ego_s_) > 0.5 * c.length + 6) continue;
    const Pose2 p = road.pose(c.s);
    OrientedBox other{0, 0, p.heading, 0.5 * c.length, 0.5 * c.width};
    road.point(c.s, c.lateral, other.cx, other.cy);
    if (boxes_overlap(me, other)) {
      st.collision = true;
      break;
    }
  }
  int lead;
  double gap, closing;
  find_lead(lead, gap, closing);
  st.lead_id = lead;
  st.lead_gap = gap;
  if (count_infractions) {
    if (st.collision && !was_colliding_) {
      ++st.collision_count;
      st.infraction = Infraction::collision;
    }
    if (!st.on_road && was_on_road_) {
      ++st.off_road_count;
      if (st.infraction == Infraction::none) st.infraction = Infraction::off_road;
    }
  }
  was_colliding_ = st.collision;
  was_on_road_ = st.on_road;
}

void Scenario::respawn() { respawn(Lanes::nearest(ego_lateral_)); }

void Scenario::respawn(int lane) {
  const Road& road = track_->road();
  lane = std::clamp(lane, 0, Lanes::count - 1);
  const double s = ego_s_;
  const double rear_s = s - spec_.centre_offset();
  road.point(rear_s, Lanes::centre(lane), ego_.x, ego_.y);
  ego_.heading = road.pose(rear_s).heading;
  ego_.steer = std::atan(spec_.wheelbase * road.curvature(s));
  steer_command_ = ego_.steer;
  ego_.speed = std::max(ego_.speed, 0.5 * cruise_);
  ego_s_ = s;
  ego_lateral_ = Lanes::centre(lane);
  traffic_.clear_around(s, lane, 15, 30);
  camera_.set_pose(ego_.x, ego_.y, ego_.heading);
  const Infraction last = status_.infraction;
  was_on_road_ = true;
  was_colliding_ = false;
  update_status(false);
  status_.infraction = last;
}

void Scenario::render(cv::Mat& out) const { render(out, nullptr); }

void Scenario::render(cv::Mat& out, cv::Mat* labels) const {
  renderer_->render(camera_, ego_s_, traffic_.cars(), out, labels);
}

}  // namespace gd::sim
