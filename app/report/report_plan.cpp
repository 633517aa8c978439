#include "app/report/report_plan.hpp"

#include <algorithm>

#include "core/util/format.hpp"

namespace gd::app {

std::string RunSpec::id() const {
  return std::string(nn::to_string(variant)) + "_dp" + shortest(dp) + "_s" + std::to_string(seed);
}

std::vector<RunSpec> ReportPlan::runs() const {
  std::vector<RunSpec> out;
  auto add = [&](nn::DropoutVariant v, double dp, std::uint64_t seed) {
    RunSpec r{v, dp, seed};
    if (std::none_of(out.begin(), out.end(), [&](const RunSpec& o) { return o.id() == r.id(); })) out.push_back(r);
  };
  // Seed by seed, so that a report cut short still holds complete, paired seeds.
  for (std::uint64_t s : seeds) {
    add(nn::DropoutVariant::uniform, uniform_dp, s);
    add(nn::DropoutVariant::real, gaze_dp, s);
    add(nn::DropoutVariant::estimated, gaze_dp, s);
    if (blob) add(nn::DropoutVariant::blob, gaze_dp, s);
    if (matched_uniform) add(nn::DropoutVariant::uniform, matched_uniform_dp, s);
    for (double dp : dp_sweep) {
      add(nn::DropoutVariant::uniform, dp, s);
      add(nn::DropoutVariant::real, dp, s);
    }
  }
  return out;
}

std::vector<std::uint64_t> first_seeds(int n) {
  std::vector<std::uint64_t> s;
  for (int i = 1; i <= n; ++i) s.push_back(static_cast<std::uint64_t>(i));
  return s;
}

ReportPlan quick_plan() { return ReportPlan{}; }

// Networks that drive (93 min on two cores; the goal is an hour): 4 x 100 s at 20 fps per seen
// track (12,000 training frames) with 30% recovery frames, one DAgger round, and the methods of
// Table 2 only (docs/report.md).
ReportPlan standard_plan() {
  ReportPlan p;
  p.name = "standard";
  p.sim = full_plan().sim;  // the paper-scale data, with more recovery frames
  p.sim.recovery = 0.3;
  p.dp_sweep = {};
  p.blob = false;
  p.matched_uniform = false;
  p.mc_stride = 8;
  p.gaze_epochs = 8;
  p.gaze_frame_stride = 4;
  p.dagger.rounds = 1;
  p.closed_loop_episodes = 2;
  return p;
}

ReportPlan full_plan() {
  ReportPlan p;
  p.name = "full";
  // 5 tracks x 4 trials x 100 s x 20 fps = 40,000 frames, of which the seen tracks give 16,000.
  p.sim.trials = 4;
  p.sim.seconds = 100;
  p.sim.fps = 20;
  p.seeds = first_seeds(5);
  p.dp_sweep = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  p.mc_stride = 4;
  p.gaze_epochs = 20;
  p.closed_loop_episodes = 2;
  return p;
}

}  // namespace gd::app
