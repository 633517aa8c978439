// A driving model set in a model file (kind "driving"): the `follow` and `overtake` PilotNets, the
// dropout variant and dp they were trained with, the input spec, per-network status, training data and
// label hashes, metrics at save time and a free-form object. An overtake network trained on too few
// frames is stored as "not_trained" without tensors and the follow network serves in its place.
// Loading checks everything (model_file.hpp's container checks, then kind, architecture against the
// blobs: names, shapes, sizes) and refuses a mismatch with an InputError naming the file and the check.
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/nn/input_spec.hpp"
#include "core/nn/model_file.hpp"
#include "core/nn/pilotnet.hpp"
#include "core/util/problem.hpp"

namespace gd::nn {

enum class DropoutVariant { uniform, real, estimated, blob };
std::string_view to_string(DropoutVariant v);
std::optional<DropoutVariant> parse_dropout_variant(std::string_view s);
// The paper's defaults: 0.1 for uniform, 0.7 for the gaze variants.
float default_dp(DropoutVariant v);

// trained: weights from training; initialised: seeded initial weights (tests, golden files);
// not_trained: too few frames, no tensors stored, the follow network serves.
enum class NetworkStatus { trained, initialised, not_trained };
std::string_view to_string(NetworkStatus s);
std::optional<NetworkStatus> parse_network_status(std::string_view s);

struct NetworkInfo {
  NetworkStatus status = NetworkStatus::initialised;
  std::int64_t frames = 0;  // training frames it saw
  std::string note;
};

struct DrivingModelInfo {
  DropoutVariant variant = DropoutVariant::real;
  float dp = 0.7f;
  InputSpec input;
  NetworkInfo follow, overtake{NetworkStatus::not_trained, 0, ""};
  std::string data_hash, label_hash;                   // of the training drives and their labels
  nlohmann::json training = nlohmann::json::object();  // free-form details (epochs, seed, ...)
  nlohmann::json metrics = nlohmann::json::object();   // at save time (val MSE/MAE, ...)
  nlohmann::json extra = nlohmann::json::object();     // free-form
};

struct DrivingModel {
  DrivingModelInfo info;
  std::unique_ptr<PilotNet> follow;
  std::unique_ptr<PilotNet> overtake;  // null when info.overtake.status == not_trained

  // The network for a frame by its overtake label (follow serves when there is no overtake network).
  PilotNet& network_for(bool overtake_frame) { return overtake_frame && overtake ? *overtake : *follow; }
  bool overtake_served_by_follow() const { return !overtake; }
};

// The header JSON of a driving model (without the tensor table), as save_driving_model writes it.
nlohmann::json driving_model_header(const DrivingModelInfo& info);
// Writes follow (and overtake unless info.overtake.status is not_trained; then pass nullptr) atomically.
// Tensors are named "follow/conv1.weight", ... Throws IoError.
void save_driving_model(const std::filesystem::path& path, const DrivingModelInfo& info, const PilotNet& follow,
                        const PilotNet* overtake);
// Reads and checks a driving model; networks use `pool`. A not-trained overtake network adds a warning
// to `warnings` (when given). Throws InputError naming the file and every failed check.
DrivingModel load_driving_model(const std::filesystem::path& path, ThreadPool& pool, Problems* warnings = nullptr);
// The same from a container that was already read.
DrivingModel driving_model_from(const ModelFile& file, ThreadPool& pool, Problems* warnings = nullptr);

}  // namespace gd::nn
