// A dataset: a folder of drives plus an optional dataset.json naming the seen and unseen tracks and
// the current driving and gaze models (paths relative to the dataset).
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/util/problem.hpp"

namespace gd {

struct DatasetMeta {
  bool has_file = false;  // without dataset.json every drive counts as seen
  std::vector<std::string> seen, unseen;
  std::string model, gaze_model;  // relative paths; empty when unset
  nlohmann::json extra = nlohmann::json::object();
};

enum class TrackSplit { seen, unseen };
const char* to_string(TrackSplit s);

class Dataset {
 public:
  // Reads dataset.json (when present) and lists the sub-folders holding a drive.json, sorted by name.
  static Dataset open(const std::filesystem::path& dir, Problems& problems);

  const std::filesystem::path& path() const { return dir_; }
  const DatasetMeta& meta() const { return meta_; }
  const std::vector<std::filesystem::path>& drive_dirs() const { return drive_dirs_; }
  TrackSplit split_of(const std::string& track) const;
  std::optional<std::filesystem::path> model_path() const;
  std::optional<std::filesystem::path> gaze_model_path() const;

 private:
  std::filesystem::path dir_;
  DatasetMeta meta_;
  std::vector<std::filesystem::path> drive_dirs_;
};

bool is_drive_folder(const std::filesystem::path& dir);
bool is_dataset_folder(const std::filesystem::path& dir);  // dataset.json, or sub-folders with drives
// The folder that holds a drive, as a dataset, when it looks like one (for the drive's split and model).
std::optional<std::filesystem::path> dataset_of_drive(const std::filesystem::path& drive_dir);

nlohmann::ordered_json dataset_json(const DatasetMeta& meta);
// Replaces dataset.json atomically (e.g. when a retrained model becomes current).
void write_dataset_json(const std::filesystem::path& dir, const DatasetMeta& meta);

// Makes `model` the dataset's current driving model (stored relative to the dataset); with
// push_history, the model current until now is appended to dataset.json's `model_history` (oldest
// first). Throws InputError or IoError when dataset.json cannot be read or written.
void set_dataset_model(const std::filesystem::path& dataset, const std::filesystem::path& model, bool push_history);
// Makes the last model of `model_history` current again and removes it from the history (the
// newer model's file is kept). Returns it (relative to the dataset), or nullopt when the history
// is empty and nothing was changed. Throws as set_dataset_model does.
std::optional<std::string> revert_dataset_model(const std::filesystem::path& dataset);

}  // namespace gd
