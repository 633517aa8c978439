// Fills PilotNet batches from prepared frames: normalised (optionally augmented) images, the keep
// maps of both dropout layers from each frame's gaze map and dp, targets, and per-sample mask keys.
// Buffers are sized once for the largest batch and reused.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/input/augment.hpp"
#include "core/input/frame_set.hpp"
#include "core/nn/pilotnet.hpp"

namespace gd {

class BatchBuilder {
 public:
  BatchBuilder(const PreparedFrames& frames, float dp, int max_batch);
  // Builds the samples of a batch on `pool` (the network's, idle between steps); each sample is
  // computed alone, so the batch is the same whatever the thread count.
  void set_pool(nn::ThreadPool* pool);

  // A batch of the frames at `indices` (into frames.refs()). With `augment`, the contrast, brightness
  // and gamma of each sample are drawn from (seed, epoch, index).
  nn::PilotNetBatch build(std::span<const std::size_t> indices, const AugmentRanges* augment = nullptr,
                          std::uint64_t seed = 0, std::uint64_t epoch = 0);
  const float* targets() const { return targets_.data(); }
  const std::uint32_t* sample_ids() const { return ids_.data(); }
  // The expected drop rate 1 - mean(K) of sample i of the last batch, averaged over both layers.
  float expected_drop_rate(int i) const;

 private:
  void fill(int b, std::size_t i, const AugmentRanges* augment, std::uint64_t seed, std::uint64_t epoch, int thread);
  const PreparedFrames& frames_;
  float dp_;
  int max_batch_;
  nn::ThreadPool* pool_ = nullptr;
  nn::FloatBuffer images_, keep1_, keep2_;
  std::vector<float> targets_;
  std::vector<std::uint32_t> ids_;
  std::vector<std::vector<float>> scratch_;  // per thread
  std::vector<cv::Mat> gaze_;                // per thread
};

}  // namespace gd
