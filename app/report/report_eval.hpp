// The report's open-loop measurements of one driving model over a prepared dataset: per split
// (seen = the validation frames, unseen = the test tracks) and per track, the deterministic MAE over
// every frame, and on every n-th frame the MC mean's MAE, the deterministic MAE of the same frames
// and the MC variance; the average expected drop rate and the always-zero baseline.
#pragma once
#include <atomic>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <optional>

#include "core/train/training_set.hpp"

namespace gd::app {

struct OpenLoopSettings {
  int mc_passes = 50;
  int mc_stride = 1;
  int threads = 2;
  std::optional<nn::DropoutVariant> test_gaze;  // default: the model's variant (the frames must be prepared for it)
};

// {"seen": {...}, "unseen": {...}, "tracks": {"T3": {...}}} with frames, mae, zero_mae, drop_rate,
// no_gaze, mc_frames, mc_mae, mc_det_mae, mc_var (null where there were no frames).
nlohmann::json evaluate_open_loop(const std::filesystem::path& model, const TrainingSet& data,
                                  const OpenLoopSettings& s, const std::atomic<bool>* cancel = nullptr);

}  // namespace gd::app
