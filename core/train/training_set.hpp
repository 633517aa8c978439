// A dataset opened for training or evaluation: its drives and labels (read-only, journal included),
// the frame split (frame_set.hpp), the prepared inputs for one dropout variant, and the hashes of the
// data and the labels that a model records.
#pragma once
#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/drive/dataset.hpp"
#include "core/drive/drive_hash.hpp"
#include "core/input/frame_set.hpp"
#include "core/train/shards.hpp"

namespace gd {

struct TrainingSetOptions {
  nn::DropoutVariant variant = nn::DropoutVariant::real;
  nn::InputSpec spec;
  GazeMapSettings gaze;
  EstimatedMapFn estimated;
  FrameSetOptions split;
  int threads = 2;
  bool train_frames = true;  // prepare the training frames (eval does not need them)
  bool test_frames = true;   // prepare the unseen tracks' frames too (eval); training does not need them
  ShardPlan shards;          // prepare only the frames of this rank's shards (docs/training.md)
  // Drives whose every frame trains, beside the dataset's: the expert's labels in the states a
  // policy reached (DAgger, docs/closed-loop.md). They never validate, so the best epoch is still
  // chosen on the dataset's own validation frames.
  std::vector<std::filesystem::path> aggregated;
};

// A drive a model was trained on, as its header records it (docs/model-format.md, "training").
struct TrainingDrive {
  std::string name;     // folder name
  std::string hash;     // drive_content_hash
  std::string pairing;  // the gaze's: "recorded", "synthetic", or "none" without gaze
};

class TrainingSet {
 public:
  // `path` is a dataset folder (or one drive folder, which then counts as seen).
  static TrainingSet open(const std::filesystem::path& path, const TrainingSetOptions& options, Problems& problems,
                          const PreparedFrames::ProgressFn& progress = nullptr,
                          const std::atomic<bool>* cancel = nullptr);

  const std::filesystem::path& path() const { return path_; }
  const PreparedFrames& frames() const { return frames_; }
  const std::vector<DriveInput>& inputs() const { return inputs_; }
  const Drive& drive(int i) const { return *drives_[static_cast<std::size_t>(i)]; }
  // Of the prepared frames: with shards, this rank's only.
  const FrameSetCounts& counts() const { return counts_; }
  const std::string& data_hash() const { return data_hash_; }
  const std::string& label_hash() const { return label_hash_; }
  // The drives of the seen tracks (those training takes frames from), in order.
  std::vector<TrainingDrive> training_drives() const;
  bool cancelled() const { return cancelled_; }
  const ShardPlan& shards() const { return shards_; }

 private:
  std::filesystem::path path_;
  std::vector<std::unique_ptr<Drive>> drives_;
  std::vector<DriveInput> inputs_;
  PreparedFrames frames_;
  FrameSetCounts counts_;
  std::string data_hash_, label_hash_;
  bool cancelled_ = false;
  ShardPlan shards_;
};

}  // namespace gd
