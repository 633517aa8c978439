// Predictions for frames of one drive, taken from the drive's prediction cache where it holds them
// and computed with the predictor for the rest (the cache is written back only when asked: read-only
// commands never write into a drive).
#pragma once
#include <atomic>
#include <span>
#include <string>
#include <vector>

#include "core/infer/predictor.hpp"
#include "core/infer/result_cache.hpp"

namespace gd {

struct DrivePredictionKey {
  std::string model_identity;  // model_identity(model file)
  std::string label_hash;      // LabelStore::hash()
  std::string cache_key(const Predictor& p) const {
    return prediction_cache_key(model_identity, label_hash, p.settings().mc_passes, p.gaze_variant());
  }
};

// One entry per frame of the drive; `frames` (sorted or not) are made known.
std::vector<FramePrediction> drive_predictions(const Drive& drive, const Segments& segments, Predictor& predictor,
                                               const DrivePredictionKey& key, std::span<const long> frames,
                                               bool write_cache, Problems& problems,
                                               const std::atomic<bool>* cancel = nullptr);

}  // namespace gd
