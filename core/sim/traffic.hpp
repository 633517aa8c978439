// Traffic: cars that keep their lanes at speeds below the ego's cruise speed (slowest on the right),
// following each other (and the ego) with the IDM. Cars live in road coordinates and are recycled:
// one that falls far behind the ego reappears far ahead, beyond the haze, so that the road ahead
// always holds traffic of the chosen density and no car pops into view.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/sim/rng.hpp"
#include "core/sim/vehicle.hpp"

namespace gd::sim {

enum class TrafficDensity { none, light, dense };
const char* to_string(TrafficDensity d);
std::optional<TrafficDensity> traffic_density_from_string(const std::string& s);

enum class CarShape { sedan, hatchback, suv, van, truck };

struct Car {
  int id = 0;
  int lane = 1;
  double s = 0;        // road coordinate of the body centre, m
  double lateral = 0;  // from the reference line, m (+ right)
  double speed = 0, desired_speed = 0;
  double length = 4.5, width = 1.8, height = 1.45;
  CarShape shape = CarShape::sedan;
  int tone = 120;   // body gray before lighting
  int leader = -1;  // index of the car ahead in the lane (internal)
};

class Traffic {
 public:
  // `cruise_speed`: the ego's cruise speed, which traffic speeds are drawn relative to.
  // `horizon`: how far ahead of the ego cars are kept (beyond the renderer's draw distance).
  Traffic(TrafficDensity density, std::uint64_t seed, double cruise_speed, double horizon = 900);

  // Fills the road around the ego: a slower car 80-130 m ahead in the ego's lane (so that even a
  // short drive has an overtake), the rest drawn at the density's spacing.
  void reset(double ego_s, int ego_lane);
  // Advances every car by dt; the ego (road coordinates and speed) is a leader for cars behind it.
  void update(double dt, double ego_s, double ego_lateral, double ego_speed);

  const std::vector<Car>& cars() const { return cars_; }
  const Car* find(int id) const;
  // For scripted scenarios and tests: adds a car (returns its id); remove_all empties the road.
  int add_car(int lane, double s, double speed, CarShape shape = CarShape::sedan);
  void remove_all() { cars_.clear(); }
  // Moves cars that overlap [s - behind, s + ahead] in `lane` ahead of that window (after a respawn).
  void clear_around(double s, int lane, double behind, double ahead);

 private:
  TrafficDensity density_;
  std::uint64_t seed_;
  double cruise_, horizon_;
  Rng rng_;
  std::vector<Car> cars_;
  int next_id_ = 1;
  long updates_ = 0;
  IdmParams idm_;

  double mean_spacing(int lane) const;  // 0 = no traffic in that lane
  void draw_car(Car& car, int lane);
  double last_s_in_lane(int lane, int except) const;
  void find_leaders();
};

}  // namespace gd::sim
