// Training of a driving model set (docs/method.md): the follow network on frames outside
// overtake segments, the overtake network on frames inside (not trained below a frame threshold:
// the follow network then serves), MSE with Adam, online augmentation, gaze-modulated dropout in
// training mode with a fresh mask every step. The best epoch by validation MAE is kept, and the
// model file is rewritten (atomically) whenever it improves, so that a cancel leaves the last good
// checkpoint on disk.
#pragma once
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "core/input/augment.hpp"
#include "core/nn/driving_model.hpp"
#include "core/train/training_set.hpp"

namespace gd {

struct TrainOptions {
  nn::DropoutVariant variant = nn::DropoutVariant::real;
  float dp = 0.7f;
  int epochs = 10;
  int batch = 64;
  float learning_rate = 1e-3f;
  std::uint64_t seed = 1;
  long min_overtake_frames = 200;
  // A new overtake network starts from the trained follow network's weights (it learns the lane
  // change on features of twice the frames) instead of its own random ones (docs/training.md).
  bool overtake_from_follow = true;
  bool augment = true;
  AugmentRanges augment_ranges;
  std::optional<std::filesystem::path> init;  // fine-tune this model instead of starting from scratch
  std::filesystem::path out;
  int threads = 2;
  std::string gaze_model;  // the estimated variant: the identity of the gaze model whose maps it trained on
  // The processes of the run (nullptr: this one alone). The data must have been opened with their
  // shard plan; rank 0 alone writes `out` (docs/training.md, "Several processes").
  Collective* collective = nullptr;
};

struct TrainProgress {
  std::string network;        // "follow" / "overtake"
  int epoch = 0, epochs = 0;  // 1-based epoch
  long step = 0, steps = 0;   // within the epoch
  double loss = NAN;          // running mean train MSE of the epoch
  double val_mae = NAN;       // at the end of an epoch
  double best_val_mae = NAN;
  double elapsed_s = 0, eta_s = NAN;  // over the whole run
  bool epoch_end = false;
  bool improved = false;  // this epoch was the best so far (and was saved)
};

struct NetworkResult {
  bool trained = false;
  long train_frames = 0, val_frames = 0;
  int epochs_run = 0, best_epoch = 0;
  double best_val_mae = NAN, initial_val_mae = NAN;  // initial: before training (with --init: the old model's)
  std::string note;
};

struct TrainResult {
  NetworkResult follow, overtake;
  bool interrupted = false;
  double seconds = 0;
  std::filesystem::path out;
  std::size_t bytes_sent_per_step = 0;  // by each rank, in a run of several processes
};

using TrainProgressFn = std::function<void(const TrainProgress&)>;

// Throws InputError (no training frames, an unusable --init model) and IoError (cannot write out).
TrainResult train_driving_model(const TrainingSet& data, const TrainOptions& options, const TrainProgressFn& progress,
                                const std::atomic<bool>* cancel = nullptr);

// Validation MAE (deterministic mode) of a network over prepared frames; NaN for no frames.
double validation_mae(nn::PilotNet& net, const PreparedFrames& frames, std::span<const std::size_t> indices, float dp);

}  // namespace gd
