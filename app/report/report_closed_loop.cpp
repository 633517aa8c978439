#include "app/report/report_closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "app/model_policy.hpp"
#include "core/sim/closed_loop.hpp"
#include "core/util/problem.hpp"

namespace gd::app {

using nlohmann::json;

namespace {

json summary_json(const std::vector<sim::EpisodeResult>& episodes) {
  const sim::ClosedLoopSummary s = sim::summarise(episodes);
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return {{"episodes", s.episodes},
          {"km", s.km},
          {"infractions", s.infractions},
          {"lane", s.lane},
          {"off_road", s.off_road},
          {"collision", s.collision},
          {"overtakes_started", s.overtakes_started},
          {"overtakes_succeeded", s.overtakes_succeeded},
          {"overtakes_unfinished", s.overtakes_unfinished},
          {"overtake_success", num(s.overtake_success)},
          {"distance_to_first_m", s.mean_distance_to_first},
          {"distance_between_m", s.mean_distance_between},
          {"between_is_lower_bound", s.between_is_lower_bound},
          {"infractions_per_km", s.infractions_per_km}};
}

}  // namespace

sim::ClosedLoopConfig closed_loop_config(const ClosedLoopPlan& plan, const std::string& track) {
  auto traffic = sim::traffic_density_from_string(plan.traffic);
  if (!traffic) throw InputError("", 0, "traffic", "expected none, light or dense, found '" + plan.traffic + "'");
  sim::ClosedLoopConfig c;
  c.track = track;
  c.km = plan.km;
  c.episodes = plan.episodes;
  c.traffic = *traffic;
  c.seed = plan.seed;
  return c;
}

json run_closed_loop_set(const std::string& policy_name, const std::filesystem::path& gaze_model,
                         const ClosedLoopPlan& plan, const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<ModelPolicy> model;
  sim::SteeringPolicy policy;
  if (policy_name == "expert") {
    policy = sim::expert_policy();
  } else if (policy_name == "zero") {
    policy = sim::zero_policy();
  } else {
    model = load_model_policy(policy_name, gaze_model, plan.threads);
    policy = model->policy();
  }
  json tracks = json::object();
  std::vector<sim::EpisodeResult> all;
  for (const std::string& track : plan.tracks) {
    sim::ClosedLoopConfig c = closed_loop_config(plan, track);
    c.eye_tracker = model && model->needs_eye_tracker();
    std::vector<sim::EpisodeResult> eps;
    for (int e = 0; e < plan.episodes; ++e) {
      eps.push_back(sim::run_episode(c, e, policy, [&](const sim::EpisodeResult&, const sim::ClosedLoopFrame&) {
        if (cancel && *cancel) throw InputError("", 0, "", "interrupted");
      }));
    }
    tracks[track] = summary_json(eps);
    all.insert(all.end(), eps.begin(), eps.end());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {{"tracks", tracks}, {"summary", summary_json(all)}, {"seconds", seconds}};
}

}  // namespace gd::app
