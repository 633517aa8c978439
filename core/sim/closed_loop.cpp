#include "core/sim/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/sim/expert.hpp"
#include "core/sim/gaze_model.hpp"
#include "core/sim/rng.hpp"
#include "core/sim/track_style.hpp"
#include "core/util/format.hpp"
#include "core/util/problem.hpp"

namespace gd::sim {

namespace {

// Episodes start within the first kStartRange metres of the track (after the first straight).
constexpr double kStartMin = 300, kStartRange = 10000;
// The expert releases the overtake command as its return to the home lane begins. The car then has
// until the expert's own return would be complete, and this long after, to get back within the lane
// threshold before a lane infraction can count; getting back in time completes the overtake.
constexpr double kSettleSeconds = 1.0;
constexpr int kHomeLane = 1;

}  // namespace

void validate(const ClosedLoopConfig& c) {
  Problems p;
  try {
    ticks_for_rate(c.fps, "--fps");
  } catch (const InputError& e) {
    p.append(e.problems());
  }
  try {
    track_style(c.track);
  } catch (const InputError&) {
    p.error("", 0, "--track", "expected one of T1, T2, T3, T4, T5, found '" + c.track + "'");
  }
  if (!(c.km > 0) || c.km > 100)
    p.error("", 0, "--km", "expected an episode length in (0, 100] km, found " + shortest(c.km));
  if (c.episodes < 1 || c.episodes > 1000)
    p.error("", 0, "--episodes", "expected 1..1000 episodes, found " + std::to_string(c.episodes));
  if (!(c.lane_threshold > 0) || c.lane_threshold > Lanes::width)
    p.error("", 0, "lane_threshold", "expected (0, 3.7] m, found " + shortest(c.lane_threshold));
  if (p.has_errors()) throw InputError(p);
}

namespace {

double road_length(const ClosedLoopConfig& c) { return kStartMin + kStartRange + c.km * 1000 + 1500; }

}  // namespace

const char* to_string(InfractionKind k) {
  switch (k) {
    case InfractionKind::lane:
      return "lane";
    case InfractionKind::off_road:
      return "off_road";
    case InfractionKind::collision:
      return "collision";
  }
  return "?";
}

PolicyFrame::PolicyFrame(const Scenario& sc, const std::vector<GazeSample>& gaze, bool overtake, double expert_steering,
                         long frame)
    : sc_(sc), gaze_(gaze), overtake_(overtake), expert_(expert_steering), frame_(frame) {}

const cv::Mat& PolicyFrame::view() const {
  if (view_.empty()) sc_.render(view_);
  return view_;
}

double EpisodeResult::distance_without_infraction() const {
  return infractions.empty() ? distance : infractions.front().distance;
}

ClosedLoopSummary summarise(const std::vector<EpisodeResult>& episodes) {
  ClosedLoopSummary s;
  s.episodes = static_cast<int>(episodes.size());
  double metres = 0, first = 0;
  for (const EpisodeResult& e : episodes) {
    metres += e.distance;
    first += e.distance_without_infraction();
    s.overtakes_started += e.overtakes_started;
    s.overtakes_succeeded += e.overtakes_succeeded;
    s.overtakes_unfinished += e.overtakes_unfinished;
    for (const InfractionEvent& i : e.infractions) {
      ++s.infractions;
      if (i.kind == InfractionKind::lane) ++s.lane;
      if (i.kind == InfractionKind::off_road) ++s.off_road;
      if (i.kind == InfractionKind::collision) ++s.collision;
    }
  }
  s.km = metres / 1000;
  s.mean_distance_to_first = episodes.empty() ? 0 : first / static_cast<double>(episodes.size());
  s.between_is_lower_bound = s.infractions == 0;
  s.mean_distance_between = s.infractions == 0 ? metres : metres / static_cast<double>(s.infractions);
  s.infractions_per_km = s.km > 0 ? static_cast<double>(s.infractions) / s.km : 0;
  const int finished = s.overtakes_started - s.overtakes_unfinished;
  s.overtake_success =
      finished > 0 ? static_cast<double>(s.overtakes_succeeded) / finished : std::numeric_limits<double>::quiet_NaN();
  return s;
}

double episode_start(const ClosedLoopConfig& config, int episode) {
  Rng rng(hash_key({config.seed, static_cast<std::uint64_t>(episode), 0x57a27}));
  return kStartMin + rng.uniform(0, kStartRange);
}

EpisodeResult run_episode(const ClosedLoopConfig& config, int episode, const SteeringPolicy& policy,
                          const FrameObserver& observer, std::vector<GazeSample>* gaze_out) {
  validate(config);
  ScenarioConfig sc_config;
  sc_config.track = config.track;
  sc_config.seed = hash_key({config.seed, static_cast<std::uint64_t>(episode), 1});
  sc_config.traffic = config.traffic;
  sc_config.fps = config.fps;
  sc_config.width = config.width;
  sc_config.height = config.height;
  sc_config.lane = kHomeLane;
  sc_config.start_s = episode_start(config, episode);
  sc_config.road_length = road_length(config);
  Scenario sc(sc_config);

  ExpertOptions eo;
  eo.seed = hash_key({config.seed, static_cast<std::uint64_t>(episode), 2});
  ExpertDriver expert(eo);
  expert.reset(sc);
  GazeModel gaze(hash_key({config.seed, static_cast<std::uint64_t>(episode), 3}));
  static const std::vector<GazeSample> no_gaze;
  // The eye tracker samples at t = k/60. The sample at a frame's own instant is taken before the
  // policy looks (it belongs to the frame's gaze window, as in a recorded drive); the others during
  // the step, with the scenario in its state at that instant.
  constexpr int kGazeEvery = Scenario::tick_rate / 60;
  long frame_tick = -1;
  if (config.eye_tracker)
    sc.set_tick_observer(60, [&](const Scenario& s) {
      if (s.tick() != frame_tick) gaze.sample(s, expert.intent());
    });

  EpisodeResult r;
  r.episode = episode;
  r.start_s = sc_config.start_s;
  const double goal = config.km * 1000;
  // A car held up behind slow traffic for ever would never arrive: give up at 3x the cruise time.
  const long max_frames = std::lround(3 * goal / sc.cruise_speed() * config.fps) + 1;
  // An attempt is open from the command's start until the car is back home (success), an
  // infraction, the timeout, or the end of the return window (failures).
  bool in_overtake = false, attempt_open = false, returning = false;
  // The timeout runs from the start and again each time the expert moves on to pass the next car.
  double passing_since = 0, return_until = 0;
  int passing_id = -1;
  auto home_offset = [&](const EgoStatus& st) {
    return std::fabs(st.lateral - Lanes::centre(expert.intent().home_lane));
  };
  for (long frame = 0; sc.status().distance < goal && frame < max_frames; ++frame) {
    const ExpertDecision d = expert.decide(sc);
    const double t = sc.time();
    if (d.overtake_button && !in_overtake) {
      ++r.overtakes_started;
      attempt_open = true;
      returning = false;
      passing_since = t;
      passing_id = expert.intent().overtaken_id;
    } else if (!d.overtake_button && in_overtake) {
      returning = true;
      return_until = t + kSettleSeconds;
    }
    if (returning && expert.intent().manoeuvre == Manoeuvre::change_back) return_until = t + kSettleSeconds;
    if (in_overtake && expert.intent().overtaken_id != passing_id) {
      passing_since = t;
      passing_id = expert.intent().overtaken_id;
    }
    in_overtake = d.overtake_button;
    frame_tick = sc.tick();
    if (config.eye_tracker && frame_tick % kGazeEvery == 0) gaze.sample(sc, expert.intent());

    const PolicyFrame input(sc, config.eye_tracker ? gaze.samples() : no_gaze, d.overtake_button, d.label_deg, frame);
    double command = policy(input);
    if (!std::isfinite(command)) command = 0;  // a policy that fails steers straight, and is seen to
    sc.set_cruise_speed(d.cruise_speed);
    const EgoStatus& st = sc.step(command);

    const bool back_home = home_offset(st) <= config.lane_threshold, in_manoeuvre = in_overtake || returning;
    if (returning && (back_home || st.t >= return_until)) {
      returning = false;
      if (attempt_open && back_home) ++r.overtakes_succeeded;
      attempt_open = false;
    }
    std::optional<InfractionKind> kind;
    if (st.infraction == Infraction::collision)
      kind = InfractionKind::collision;
    else if (st.infraction == Infraction::off_road)
      kind = InfractionKind::off_road;
    else if (!in_overtake && !returning && !back_home)
      kind = InfractionKind::lane;
    InfractionEvent event;
    if (kind) {
      event = {*kind, frame, st.distance, in_manoeuvre};
      r.infractions.push_back(event);
      attempt_open = returning = false;
      const int home = expert.intent().home_lane;
      sc.respawn(home);
      expert.take_over(sc, home);
    } else if (in_overtake && st.t - passing_since > config.overtake_timeout) {
      attempt_open = false;  // the command is dropped; the attempt has failed
      expert.take_over(sc, expert.intent().home_lane);
    }
    r.frames = frame + 1;
    r.distance = sc.status().distance;
    if (observer) observer(r, {input, command, kind ? &r.infractions.back() : nullptr});
  }
  if (attempt_open) ++r.overtakes_unfinished;
  if (gaze_out) *gaze_out = gaze.take_samples();
  return r;
}

std::vector<EpisodeResult> run_closed_loop(const ClosedLoopConfig& config, const SteeringPolicy& policy,
                                           const std::function<void(int, double)>& progress) {
  validate(config);
  std::vector<EpisodeResult> out;
  for (int e = 0; e < config.episodes; ++e) {
    out.push_back(run_episode(config, e, policy, [&](const EpisodeResult& r, const ClosedLoopFrame&) {
      if (progress && r.frames % 20 == 0) progress(e, r.distance / 1000);
    }));
    if (progress) progress(e, out.back().distance / 1000);
  }
  return out;
}

SteeringPolicy expert_policy() {
  return [](const PolicyFrame& f) { return f.expert_steering(); };
}

SteeringPolicy zero_policy() {
  return [](const PolicyFrame&) { return 0.0; };
}

}  // namespace gd::sim
