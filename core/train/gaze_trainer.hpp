// Training of the gaze network (Pix2Pix; docs/gaze-network.md): the U-Net generator maps the whole
// grayscale frame to the real gaze map scaled to [0,1] by its maximum, first by L1 alone (`gan` off),
// or with the PatchGAN discriminator on (frame, map) pairs and the Pix2Pix loss cGAN + lambda * L1
// (lambda 100), Adam lr 2e-4, beta1 0.5 for both networks, the learning rate constant for the first half
// of the epochs and decayed linearly to zero over the second (Pix2Pix's schedule). Data: the seen tracks
// of a dataset with the driving model's split rule (core/input/frame_set.hpp: a seen track with several
// drives validates on its last drive by folder name, a track with one drive on its last 15%; frames in
// exclude segments are left out); frames without gaze have no target and are skipped. Every frame is
// decoded once (PreparedFrames). After each epoch the validation KL and CC (against the real maps, as
// `gaze eval` computes them) are measured and the model file is rewritten atomically when KL improved,
// so a cancel leaves the best checkpoint on disk.
#pragma once
#include <array>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "core/gaze/gaze_map.hpp"
#include "core/input/augment.hpp"
#include "core/nn/gaze_model.hpp"
#include "core/train/training_set.hpp"

namespace gd {

// The prepared data: the frames of the seen tracks at the network's size, their targets (train) and
// their real maps (validation).
class GazeTrainingData {
 public:
  using ProgressFn = PreparedFrames::ProgressFn;
  // `path` is a dataset folder (or one drive). Throws InputError for unreadable drives.
  // With shards, only this rank's frames are prepared (docs/training.md, "Several processes").
  static GazeTrainingData open(const std::filesystem::path& path, const nn::GazeNetConfig& config,
                               const GazeMapSettings& real, Problems& problems, const ProgressFn& progress = nullptr,
                               const std::atomic<bool>* cancel = nullptr, int threads = 2,
                               const ShardPlan& shards = {});

  const TrainingSet& set() const { return set_; }
  const nn::GazeNetConfig& config() const { return config_; }
  const GazeMapSettings& real_settings() const { return real_; }
  // Indices into set().frames() of the train and validation frames that have a real map.
  const std::vector<std::size_t>& train() const { return train_; }
  const std::vector<std::size_t>& val() const { return val_; }
  long frames_without_gaze() const { return without_gaze_; }
  // The L1 target of a train frame: 8-bit, the real map scaled by 255 / its max (W*H bytes).
  const std::uint8_t* target(std::size_t frame) const;
  // The real map of a validation frame (CV_32F H x W, sum 1).
  const cv::Mat& real_map(std::size_t frame) const;
  bool cancelled() const { return set_.cancelled(); }

 private:
  TrainingSet set_;
  nn::GazeNetConfig config_;
  GazeMapSettings real_;
  std::vector<std::size_t> train_, val_;
  std::vector<std::uint8_t> targets_;     // per prepared frame (train frames only filled)
  std::vector<std::size_t> target_slot_;  // prepared frame -> slot in targets_
  std::vector<cv::Mat> val_maps_;         // per prepared frame (validation frames only)
  long without_gaze_ = 0;
};

struct GazeTrainOptions {
  nn::GazeNetConfig config;
  int epochs = 20;
  int batch = 16;
  bool gan = true;
  float lambda_l1 = 100.0f;
  float learning_rate = 2e-4f, beta1 = 0.5f;
  bool lr_decay = true;  // constant for the first half of the epochs, then linear to 0
  std::uint64_t seed = 1;
  bool augment = true;
  // Train and validate on every n-th frame of each drive only: at 20 fps neighbouring frames are
  // near copies, so a stride buys epochs over more drives at the same cost.
  int frame_stride = 1;
  // Wider than the driving model's: the unseen tracks' light (a city at dusk has half the mean
  // brightness of the seen tracks, fog a third less contrast) is out of reach of the driving
  // model's ranges, and the gaze network then fails there (docs/gaze-network.md, "Defaults").
  AugmentRanges augment_ranges{0.5f, 0.3f, 0.7f};
  int threads = 2;
  std::filesystem::path out;
  // The processes of the run (nullptr: this one alone); the data must have been opened with their
  // shard plan. Rank 0 alone writes `out`.
  Collective* collective = nullptr;
};

struct GazeTrainProgress {
  int epoch = 0, epochs = 0;         // 1-based
  long step = 0, steps = 0;          // within the epoch
  double l1 = NAN;                   // running mean of the epoch's L1 (per pixel, maps in [0,1])
  double d_loss = NAN, g_gan = NAN;  // running means of the discriminator loss and the generator's cGAN term
  double val_kl = NAN, val_cc = NAN, best_val_kl = NAN;  // at the end of an epoch
  double elapsed_s = 0, eta_s = NAN;
  bool epoch_end = false, improved = false;
};

struct GazeTrainResult {
  bool saved = false;
  long train_frames = 0, val_frames = 0, frames_without_gaze = 0;
  int epochs_run = 0, best_epoch = 0;
  double best_val_kl = NAN, best_val_cc = NAN;
  double blob_val_kl = NAN, blob_val_cc = NAN;        // the centre blob on the same frames
  double initial_val_kl = NAN, initial_val_cc = NAN;  // the initial network
  bool interrupted = false;
  double seconds = 0;
  std::filesystem::path out;
  std::size_t bytes_sent_per_step = 0;  // by each rank, in a run of several processes (both networks)
};

using GazeTrainProgressFn = std::function<void(const GazeTrainProgress&)>;

// Throws InputError (no training frames with gaze) and IoError (cannot write out).
GazeTrainResult train_gaze_network(const GazeTrainingData& data, const GazeTrainOptions& options,
                                   const GazeTrainProgressFn& progress, const std::atomic<bool>* cancel = nullptr);

struct GazeValidation {
  double kl = NAN, cc = NAN;            // means over the frames
  double blob_kl = NAN, blob_cc = NAN;  // the centre blob's
  long frames = 0;
};
// The generator's validation KL and CC (deterministic mode) over `frames` of the data.
GazeValidation validate_gaze(nn::GazeGenerator& generator, const GazeTrainingData& data,
                             const std::vector<std::size_t>& frames);
// The sums behind the means: kl, cc, blob kl, blob cc, over batches of 32 in the order given.
std::array<double, 4> gaze_validation_sums(nn::GazeGenerator& generator, const GazeTrainingData& data,
                                           std::span<const std::size_t> frames);

}  // namespace gd
