// The simulator's step API: one ego car on a built-in track with traffic, driven by whoever calls
// step() with a steering command -- the expert driver when making drives, a trained policy in
// closed-loop evaluation. Speed is kept by the car's own cruise control (IDM behind the car ahead
// in the ego's path), so a policy only steers.
//
// Usage:
//   Scenario sc({.track = "T3", .seed = 7, .traffic = TrafficDensity::light, .fps = 20});
//   cv::Mat view;
//   while (sc.status().distance < 5000) {
//     sc.render(view);                          // 8-bit gray, width x height
//     EgoStatus st = sc.step(policy(view));     // road-wheel angle, degrees, + = right
//     if (st.infraction != Infraction::none) sc.respawn();
//   }
//
// Time advances in fixed physics ticks of 1/600 s; step() holds the command for 600/fps ticks, so
// fps must divide 600 (10, 12, 15, 20, 24, 25, 30, 40, 50, 60, ...). The same config and the same
// sequence of commands give the same states, bit for bit.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/sim/camera.hpp"
#include "core/sim/painter.hpp"
#include "core/sim/track.hpp"
#include "core/sim/traffic.hpp"
#include "core/sim/vehicle.hpp"

namespace gd::sim {

class Renderer;

struct ScenarioConfig {
  std::string track = "T1";
  std::uint64_t seed = 1;  // traffic draws
  TrafficDensity traffic = TrafficDensity::light;
  double fps = 20;                // step() advances 1/fps seconds
  int width = 320, height = 160;  // render() size
  int lane = 1;                   // start lane: 0 left, 1 middle, 2 right
  double start_s = 0;             // start position along the track, m
  double road_length = 30000;     // m of track to build (longer drives need more)
  double cruise_speed = 0;        // m/s; 0 = the track's cruise speed
  CameraSpec camera;
};

enum class Infraction { none, off_road, collision };
const char* to_string(Infraction i);

// The ego's situation after a step (or a reset). Offsets are measured at the body centre.
struct EgoStatus {
  double t = 0;                                 // s since reset
  double s = 0;                                 // position along the track, m
  double distance = 0;                          // progress along the track since reset (s - start), m
  double odometer = 0;                          // path length driven since reset, m
  double speed = 0;                             // m/s
  double steering_deg = 0;                      // actual road-wheel angle (after the actuator limits), + right
  double lateral = 0;                           // from the reference line (centre of lane 1), m, + right
  int lane = 1;                                 // nearest lane, 0..2
  double lane_offset = 0;                       // from the nearest lane's centre, m, + right
  double heading_error_deg = 0;                 // car heading minus road heading, + = pointing right of the road
  bool on_road = true;                          // the whole body between the outer edge lines
  bool collision = false;                       // the body overlaps a traffic car now
  Infraction infraction = Infraction::none;     // one that began during the last step
  int off_road_count = 0, collision_count = 0;  // infractions since reset
  int lead_id = -1;                             // the car ahead in the ego's path (-1 none) and the bumper gap to it
  double lead_gap = 1e9;
};

// The physics ticks per period of `rate` Hz; throws InputError naming `field` unless the rate divides
// Scenario::tick_rate.
int ticks_for_rate(double rate, const char* field);

class Scenario {
 public:
  static constexpr int tick_rate = 600;  // physics ticks per second

  // Builds the track and resets. Throws InputError for an unknown track or an fps that does not
  // divide the tick rate.
  explicit Scenario(ScenarioConfig config);
  // Shares an already built track (must be config.track, at least config.road_length long).
  Scenario(ScenarioConfig config, std::shared_ptr<const Track> track);
  ~Scenario();
  Scenario(const Scenario&) = delete;
  Scenario& operator=(const Scenario&) = delete;

  // Back to the start: ego at the centre of the start lane at cruise speed, traffic redrawn from
  // the seed, time and counters zero.
  void reset();

  // Holds `steering_deg` (road-wheel angle, + right; limited to +-35 deg and 30 deg/s) for one
  // frame period, then returns the new status.
  const EgoStatus& step(double steering_deg);

  // The driver view now: 8-bit gray, width x height (`out` is reallocated only when needed).
  // `labels`, when given, receives a PixelClass per pixel (for tests and the gaze model's checks).
  // Const for the scenario's state; it uses the scenario's render buffers, so one thread at a time.
  void render(cv::Mat& out) const;
  void render(cv::Mat& out, cv::Mat* labels) const;

  // After an infraction: puts the ego at the centre of the nearest lane (or of `lane`) at its
  // current position, heading along the road, steering straight, and moves traffic out of its way.
  // Counters stay.
  void respawn();
  void respawn(int lane);

  const EgoStatus& status() const { return status_; }
  double time() const { return static_cast<double>(tick_) / tick_rate; }
  long tick() const { return tick_; }
  double frame_period() const { return 1.0 / config_.fps; }
  const ScenarioConfig& config() const { return config_; }
  const Track& track() const { return *track_; }
  const Road& road() const { return track_->road(); }
  const VehicleSpec& ego_spec() const { return spec_; }
  const VehicleState& ego() const { return ego_; }
  const Traffic& traffic() const { return traffic_; }
  Traffic& traffic() { return traffic_; }  // for scripted scenarios (add_car, ...)
  double cruise_speed() const { return cruise_; }
  void set_cruise_speed(double mps) { cruise_ = mps; }
  // The view camera, placed at the ego's current pose.
  const Camera& camera() const { return camera_; }
  // Road coordinates of the ego's body centre.
  double ego_s() const { return ego_s_; }
  double ego_lateral() const { return ego_lateral_; }

  // Calls `fn` at `rate_hz` (must divide the tick rate) during step(), at the instants
  // t = k / rate_hz (k = 0, 1, ...), with the scenario in its state at that instant; used to sample
  // the simulated eye tracker at 60 Hz between frames. The first call happens at t = 0 during the
  // first step.
  void set_tick_observer(double rate_hz, std::function<void(const Scenario&)> fn);

 private:
  ScenarioConfig config_;
  std::shared_ptr<const Track> track_;
  VehicleSpec spec_;
  VehicleState ego_;
  Traffic traffic_;
  Camera camera_;
  std::unique_ptr<Renderer> renderer_;
  EgoStatus status_;
  long tick_ = 0;
  int ticks_per_frame_ = 30;
  double steer_command_ = 0, cruise_ = 0;
  double ego_s_ = 0, ego_lateral_ = 0, start_s_ = 0;
  bool was_on_road_ = true, was_colliding_ = false;
  int observer_every_ = 0;
  std::function<void(const Scenario&)> observer_;

  void physics_tick(double dt);
  void update_status(bool count_infractions);
  void find_lead(int& id, double& gap, double& closing) const;
};

}  // namespace gd::sim
