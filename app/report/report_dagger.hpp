// DAgger (Ross, Gordon and Bagnell, AISTATS 2011) for the report's standard plan: a model drives
// the seen tracks in closed loop while the expert rides along, each episode is recorded as a drive
// whose labels are the expert's steering in the states the model reached (docs/closed-loop.md,
// "Recording"), and the next model trains on the dataset plus every drive recorded so far.
#pragma once
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "app/report/report_closed_loop.hpp"

namespace gd::app {

// Drives `model` (with `gaze_model` for the estimated variant) over the plan's episodes (on the seen
// tracks) and writes them as drives `dir/<track>_eNN`, replacing what is there. Returns the drive
// folders. Throws InputError("interrupted") when `cancel` is set.
std::vector<std::filesystem::path> record_on_policy(const std::filesystem::path& model,
                                                    const std::filesystem::path& gaze_model, const ClosedLoopPlan& plan,
                                                    const std::filesystem::path& dir,
                                                    const std::atomic<bool>* cancel = nullptr);

}  // namespace gd::app
