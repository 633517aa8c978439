// What `gazedrop report` runs: the simulated dataset (or the user's), the seeds, the dropout
// settings of each experiment, the MC passes, the gaze network's training and the closed-loop
// episodes. `--quick` takes about half an hour on two cores, `--standard` (networks that drive,
// DAgger on the seen tracks) 93 minutes measured against a goal of an hour, `--full` approaches
// the paper's ~40,000 training images; docs/report.md lists them.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/nn/driving_model.hpp"

namespace gd::app {

struct SimPlan {
  std::vector<std::string> tracks = {"T1", "T2", "T3", "T4", "T5"};
  int trials = 3;
  double seconds = 40, fps = 10, recovery = 0.1;
  std::uint64_t seed = 7;
};

// One driving model to train: a dropout variant at a drop probability, with a seed.
struct RunSpec {
  nn::DropoutVariant variant = nn::DropoutVariant::uniform;
  double dp = 0.1;
  std::uint64_t seed = 1;
  std::string id() const;  // "real_dp0.7_s2"
};

// DAgger rounds after each method's first training (report_dagger.hpp): episodes on the seen tracks.
struct DaggerPlan {
  int rounds = 0;
  double km = 3;
  int episodes = 2;
  std::string traffic = "light";
};

struct ReportPlan {
  std::string name = "quick";  // quick, standard or full
  SimPlan sim;
  std::vector<std::uint64_t> seeds = {1, 2, 3};
  std::vector<double> dp_sweep = {0.1, 0.3, 0.5, 0.7};  // for uniform and real (the paper's Fig. 4)
  double gaze_dp = 0.7, uniform_dp = 0.1;               // the methods at their chosen dp
  double matched_uniform_dp = 0.66;                     // uniform at the gaze variants' average drop rate
  bool blob = true, matched_uniform = true;             // train these two besides uniform, real, estimated
  int epochs = 10;
  bool overtake_from_follow = true;  // the overtake network starts from the follow network (trainer.hpp)
  DaggerPlan dagger;
  int mc_passes = 50;
  int mc_stride = 6;  // MC on every n-th evaluated frame (the deterministic MAE uses every frame)
  // The gaze network.
  int gaze_epochs = 8;
  int gaze_frame_stride = 1;  // the gaze network trains on every n-th frame of each drive
  bool gaze_gan = true;
  // Closed loop on the unseen tracks: one episode of `km` per track, traffic setting and seed.
  double closed_loop_km = 2;
  int closed_loop_episodes = 1;
  std::vector<std::string> closed_loop_traffic = {"none", "light"};
  int threads = 2;

  // Every driving model the report trains, in the order it trains them (shared ones once).
  std::vector<RunSpec> runs() const;
};

ReportPlan quick_plan();
ReportPlan standard_plan();
ReportPlan full_plan();
// The first `n` seeds 1..n.
std::vector<std::uint64_t> first_seeds(int n);

}  // namespace gd::app
