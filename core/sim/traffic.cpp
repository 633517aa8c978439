#include "core/sim/traffic.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/sim/road.hpp"

namespace gd::sim {

const char* to_string(TrafficDensity d) {
  switch (d) {
    case TrafficDensity::none:
      return "none";
    case TrafficDensity::light:
      return "light";
    case TrafficDensity::dense:
      return "dense";
  }
  return "light";
}

std::optional<TrafficDensity> traffic_density_from_string(const std::string& s) {
  if (s == "none") return TrafficDensity::none;
  if (s == "light") return TrafficDensity::light;
  if (s == "dense") return TrafficDensity::dense;
  return std::nullopt;
}

Traffic::Traffic(TrafficDensity density, std::uint64_t seed, double cruise_speed, double horizon)
    : density_(density), seed_(seed), cruise_(cruise_speed), horizon_(horizon), rng_(seed) {
  idm_.time_headway = 1.3;
}

double Traffic::mean_spacing(int lane) const {
  switch (density_) {
    case TrafficDensity::none:
      return 0;
    case TrafficDensity::light:
      return lane == 1 ? 230 : lane == 2 ? 340 : 0;
    case TrafficDensity::dense:
      return lane == 1 ? 120 : lane == 2 ? 150 : 420;
  }
  return 0;
}

void Traffic::draw_car(Car& c, int lane) {
  c.lane = lane;
  c.lateral = Lanes::centre(lane) + rng_.normal(0, 0.12);
  // Trucks keep right; speeds relative to the ego's cruise speed, slowest on the right.
  const double u = rng_.uniform();
  if (lane == 2 && u < 0.35)
    c.shape = CarShape::truck;
  else if (u < 0.45)
    c.shape = CarShape::sedan;
  else if (u < 0.65)
    c.shape = CarShape::hatchback;
  else if (u < 0.85)
    c.shape = CarShape::suv;
  else
    c.shape = CarShape::van;
  switch (c.shape) {
    case CarShape::sedan:
      c.length = 4.6;
      c.width = 1.8;
      c.height = 1.45;
      break;
    case CarShape::hatchback:
      c.length = 4.1;
      c.width = 1.75;
      c.height = 1.5;
      break;
    case CarShape::suv:
      c.length = 4.8;
      c.width = 1.9;
      c.height = 1.75;
      break;
    case CarShape::van:
      c.length = 5.3;
      c.width = 2.0;
      c.height = 2.2;
      break;
    case CarShape::truck:
      c.length = 13.0;
      c.width = 2.5;
      c.height = 3.8;
      break;
  }
  static const int palette[] = {34, 52, 70, 96, 120, 150, 172, 196, 218};
  c.tone = palette[rng_.uniform_int(0, 8)];
  const double lo = lane == 2 ? 0.58 : lane == 1 ? 0.64 : 0.9;
  const double hi = lane == 2 ? 0.72 : lane == 1 ? 0.80 : 0.96;
  c.desired_speed = cruise_ * rng_.uniform(lo, hi) * (c.shape == CarShape::truck ? 0.96 : 1.0);
  c.speed = c.desired_speed;
  c.leader = -1;
}

double Traffic::last_s_in_lane(int lane, int except) const {
  double last = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cars_.size(); ++i)
    if (static_cast<int>(i) != except && cars_[i].lane == lane) last = std::max(last, cars_[i].s);
  return last;
}

void Traffic::reset(double ego_s, int ego_lane) {
  rng_ = Rng(seed_);
  cars_.clear();
  next_id_ = 1;
  updates_ = 0;
  for (int lane = 0; lane < Lanes::count; ++lane) {
    const double spacing = mean_spacing(lane);
    if (spacing <= 0) continue;
    double s = lane == ego_lane ? ego_s + rng_.uniform(80, 130) : ego_s + rng_.uniform(-60, 0.8 * spacing);
    while (s < ego_s + horizon_) {
      if (lane == ego_lane || std::fabs(s - ego_s) > 20) {
        Car c;
        c.id = next_id_++;
        draw_car(c, lane);
        c.s = s;
        cars_.push_back(c);
      }
      s += 35 + rng_.exponential(spacing - 35);
    }
  }
  find_leaders();
}

int Traffic::add_car(int lane, double s, double speed, CarShape shape) {
  Car c;
  c.id = next_id_++;
  draw_car(c, lane);
  c.lateral = Lanes::centre(lane);
  c.shape = shape;
  if (shape == CarShape::truck) {
    c.length = 13.0;
    c.width = 2.5;
    c.height = 3.8;
  } else {
    c.length = 4.6;
    c.width = 1.8;
    c.height = 1.45;
  }
  c.s = s;
  c.speed = c.desired_speed = speed;
  cars_.push_back(c);
  find_leaders();
  return c.id;
}

const Car* Traffic::find(int id) const {
  for (const Car& c : cars_)
    if (c.id == id) return &c;
  return nullptr;
}

void Traffic::clear_around(double s, int lane, double behind, double ahead) {
  for (std::size_t i = 0; i < cars_.size(); ++i) {
    Car& c = cars_[i];
    if (c.lane != lane) continue;
    if (c.s + 0.5 * c.length > s - behind && c.s - 0.5 * c.length < s + ahead) c.s = s + ahead + 0.5 * c.length + 10;
  }
  find_leaders();
}

void Traffic::find_leaders() {
  for (std::size_t i = 0; i < cars_.size(); ++i) {
    int best = -1;
    double best_s = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < cars_.size(); ++j) {
      if (j == i || cars_[j].lane != cars_[i].lane) continue;
      if (cars_[j].s > cars_[i].s && cars_[j].s < best_s) {
        best_s = cars_[j].s;
        best = static_cast<int>(j);
      }
    }
    cars_[i].leader = best;
  }
}

void Traffic::update(double dt, double ego_s, double ego_lateral, double ego_speed) {
  if (cars_.empty()) return;
  // Recycle cars far behind to beyond the horizon, keeping each lane's spacing.
  bool moved = false;
  for (std::size_t i = 0; i < cars_.size(); ++i) {
    Car& c = cars_[i];
    if (c.s > ego_s - 150) continue;
    double weights[Lanes::count], total = 0;
    for (int lane = 0; lane < Lanes::count; ++lane) {
      weights[lane] = mean_spacing(lane) > 0 ? 1.0 / mean_spacing(lane) : 0;
      total += weights[lane];
    }
    double pick = rng_.uniform(0, total);
    int lane = 0;
    while (lane < Lanes::count - 1 && pick >= weights[lane]) pick -= weights[lane++];
    const int id = c.id;
    draw_car(c, lane);
    c.id = id;
    const double last = last_s_in_lane(lane, static_cast<int>(i));
    c.s = std::max(ego_s + horizon_ - rng_.uniform(0, 60), last + 35 + rng_.exponential(mean_spacing(lane) - 35));
    moved = true;
  }
  if (moved || updates_ % 30 == 0) find_leaders();
  ++updates_;
  for (Car& c : cars_) {
    double gap = 1e4, closing = 0;
    if (c.leader >= 0) {
      const Car& l = cars_[static_cast<std::size_t>(c.leader)];
      gap = l.s - c.s - 0.5 * (l.length + c.length);
      closing = c.speed - l.speed;
    }
    // The ego is a leader too when it is ahead in this car's lane.
    if (std::fabs(ego_lateral - c.lateral) < 2.0 && ego_s > c.s) {
      const double g = ego_s - c.s - 0.5 * (4.6 + c.length);
      if (g < gap) {
        gap = g;
        closing = c.speed - ego_speed;
      }
    }
    const double a = idm_acceleration(c.speed, c.desired_speed, gap, closing, idm_);
    c.speed = std::max(0.0, c.speed + a * dt);
    c.s += c.speed * dt;
  }
}

}  // namespace gd::sim
