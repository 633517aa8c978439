// Closed-loop evaluation: a policy steers the simulated car from the frames the simulator renders,
// through the step API, over episodes of a fixed length on one track, each from its own start. The
// expert driver rides along: it gives the follow/overtake command (as the paper's human did) and
// the steering it would command in the car's state (a reference label), and after an infraction the
// car is put back on the centre of its lane and the drive goes on (the paper's intervention).
// Infractions, overtake attempts and the paper's Table 2 figures are defined in docs/closed-loop.md.
#pragma once
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"
#include "core/sim/scenario.hpp"

namespace gd::sim {

enum class InfractionKind { lane, off_road, collision };
const char* to_string(InfractionKind k);

struct ClosedLoopConfig {
  std::string track = "T3";
  double km = 2;  // episode length, along the road
  int episodes = 1;
  TrafficDensity traffic = TrafficDensity::light;
  std::uint64_t seed = 1;  // start locations, traffic, the expert's timing, the gaze
  double fps = 20;
  int width = 320, height = 160;
  double lane_threshold = 1.2;   // m of the body centre from the home lane's centre, outside overtakes
  double overtake_timeout = 45;  // s of overtake command past one car after which the attempt has failed
  bool eye_tracker = false;      // simulate the driver's gaze (for policies that read it)
};

// What a policy sees of one frame. `view()` renders on first use, so policies that do not look
// (the expert, always-straight) cost no rendering.
class PolicyFrame {
 public:
  PolicyFrame(const Scenario& sc, const std::vector<GazeSample>& gaze, bool overtake, double expert_steering,
              long frame);
  const cv::Mat& view() const;
  const EgoStatus& status() const { return sc_.status(); }
  const std::vector<GazeSample>& gaze() const { return gaze_; }  // eye-tracker samples so far, by time
  bool overtake() const { return overtake_; }                    // the expert's command
  double expert_steering() const { return expert_; }             // deg, what the expert would command
  long frame() const { return frame_; }                          // within the episode
  double t() const { return sc_.time(); }
  bool rendered() const { return !view_.empty(); }

 private:
  const Scenario& sc_;
  const std::vector<GazeSample>& gaze_;
  bool overtake_;
  double expert_;
  long frame_;
  mutable cv::Mat view_;
};

// Returns the road-wheel angle to hold for the next frame period, degrees, + right.
using SteeringPolicy = std::function<double(const PolicyFrame&)>;

struct InfractionEvent {
  InfractionKind kind = InfractionKind::lane;
  long frame = 0;
  double distance = 0;           // m from the episode's start
  bool during_overtake = false;  // during an attempt: the command on, or the return after it
};

struct EpisodeResult {
  int episode = 0;
  double start_s = 0;   // m along the track
  double distance = 0;  // m driven along the road
  long frames = 0;
  std::vector<InfractionEvent> infractions;
  int overtakes_started = 0, overtakes_succeeded = 0;
  int overtakes_unfinished = 0;  // still under way when the episode ended: neither success nor failure
  // The distance driven before the first infraction (the whole episode when there was none).
  double distance_without_infraction() const;
};

// The paper's Table 2 over episodes.
struct ClosedLoopSummary {
  int episodes = 0;
  double km = 0;  // driven in all
  long infractions = 0, lane = 0, off_road = 0, collision = 0;
  int overtakes_started = 0, overtakes_succeeded = 0, overtakes_unfinished = 0;
  double overtake_success = 0;          // succeeded / finished attempts (NaN without any)
  double mean_distance_to_first = 0;    // m, mean over episodes
  double mean_distance_between = 0;     // m: total distance / infractions (the total when none)
  bool between_is_lower_bound = false;  // no infraction: the true figure is at least this
  double infractions_per_km = 0;
};
ClosedLoopSummary summarise(const std::vector<EpisodeResult>& episodes);

// Per frame of an episode, for recording it as a drive.
struct ClosedLoopFrame {
  const PolicyFrame& input;
  double command = 0;                           // what the policy steered
  const InfractionEvent* infraction = nullptr;  // one that began during this frame's step
};
using FrameObserver = std::function<void(const EpisodeResult& so_far, const ClosedLoopFrame& frame)>;

// Throws InputError naming every bad field (--track, --km, --episodes, --fps), before anything runs.
void validate(const ClosedLoopConfig& config);

// The start of episode `e` along the track (m): drawn from (seed, e), the same for every policy.
double episode_start(const ClosedLoopConfig& config, int episode);

// Runs one episode (0-based index) / all of them. `observer` (optional) sees every frame; it may
// call view(), which the policy then shares. Throws InputError for a bad configuration.
EpisodeResult run_episode(const ClosedLoopConfig& config, int episode, const SteeringPolicy& policy,
                          const FrameObserver& observer = {}, std::vector<GazeSample>* gaze_out = nullptr);
std::vector<EpisodeResult> run_closed_loop(const ClosedLoopConfig& config, const SteeringPolicy& policy,
                                           const std::function<void(int episode, double km_done)>& progress = {});

// The references: the expert's own steering, and always straight ahead.
SteeringPolicy expert_policy();
SteeringPolicy zero_policy();

}  // namespace gd::sim
