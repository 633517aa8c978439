// The report's closed-loop measurements: a policy (a driving model, the expert, or always
// straight) drives one episode set per unseen track and traffic setting, and the paper's Table 2
// figures are summarised over all of them (docs/closed-loop.md defines them).
#pragma once
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/sim/closed_loop.hpp"

namespace gd::app {

struct ClosedLoopPlan {
  std::vector<std::string> tracks;  // the unseen tracks (DAgger's recordings: the seen ones)
  std::string traffic = "light";
  double km = 2;
  int episodes = 1;
  std::uint64_t seed = 1;
  int threads = 2;
};

// The simulator's episode settings of `plan` on one of its tracks; InputError for a bad traffic.
sim::ClosedLoopConfig closed_loop_config(const ClosedLoopPlan& plan, const std::string& track);

// `policy` is "expert", "zero", or a driving model file (with `gaze_model` for the estimated variant).
// Returns {"tracks": {T: summary}, "summary": summary over every episode, "seconds": s}; a summary
// holds episodes, km, infractions (and by kind), overtakes_started/succeeded, overtake_success,
// distance_to_first_m, distance_between_m, between_is_lower_bound, infractions_per_km.
nlohmann::json run_closed_loop_set(const std::string& policy, const std::filesystem::path& gaze_model,
                                   const ClosedLoopPlan& plan, const std::atomic<bool>* cancel = nullptr);

}  // namespace gd::app
