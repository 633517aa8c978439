// Per-frame prediction results cached in <drive>/.gazedrop/, so that reopening a drive shows its
// uncertainty at once. A cache file is keyed by the model (its CRC32 and size), the labels' hash (the
// overtake label picks the network), the number of MC passes and the test-time gaze source; any
// change gives another key, so a stale result is never shown. Files that do not match are ignored;
// a folder that cannot be written is skipped with a note. Only the 4 newest cache files are kept.
#pragma once
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/infer/predictor.hpp"

namespace gd {

// content_identity() ("fnv64hex-size") of a model file's whole content.
std::string model_identity(const std::filesystem::path& model);
std::string prediction_cache_key(const std::string& model_identity, const std::string& label_hash, int passes,
                                 nn::DropoutVariant gaze);

// Results for every frame (unknown where not computed); all unknown when there is no valid cache.
std::vector<FramePrediction> load_prediction_cache(const std::filesystem::path& drive_dir, const std::string& key,
                                                   long frames);
// Writes atomically; false (with `note`) when the cache cannot be written (read-only folder).
bool save_prediction_cache(const std::filesystem::path& drive_dir, const std::string& key,
                           std::span<const FramePrediction> results, std::string* note = nullptr);

}  // namespace gd
