#include "app/report/report_dagger.hpp"

#include "app/episode_recorder.hpp"
#include "app/model_policy.hpp"
#include "core/util/problem.hpp"

namespace gd::app {

namespace fs = std::filesystem;

std::vector<fs::path> record_on_policy(const fs::path& model, const fs::path& gaze_model, const ClosedLoopPlan& plan,
                                       const fs::path& dir, const std::atomic<bool>* cancel) {
  auto policy = load_model_policy(model, gaze_model, plan.threads);
  std::error_code ec;
  fs::remove_all(dir, ec);  // a round cut short is recorded again whole
  fs::create_directories(dir);
  std::vector<fs::path> out;
  for (const std::string& track : plan.tracks) {
    sim::ClosedLoopConfig c = closed_loop_config(plan, track);
    c.eye_tracker = true;  // the recorded drives carry gaze, for the gaze variants' maps
    for (int e = 0; e < plan.episodes; ++e) {
      const fs::path drive = dir / episode_name(track, e);
      EpisodeRecorder recorder(drive, {"gazedrop report (DAgger)", model.string(), plan.traffic}, c, e, policy.get(),
                               true);
      std::vector<GazeSample> gaze;
      sim::run_episode(
          c, e, policy->policy(),
          [&](const sim::EpisodeResult&, const sim::ClosedLoopFrame& f) {
            if (cancel && *cancel) throw InputError("", 0, "", "interrupted");
            recorder.frame(f);
          },
          &gaze);
      recorder.finish(std::move(gaze));
      out.push_back(drive);
    }
  }
  return out;
}

}  // namespace gd::app
