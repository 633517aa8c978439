// A gaze network in a model file (kind "gaze", docs/model-format.md and docs/gaze-network.md): the Pix2Pix
// U-Net generator (the discriminator only trains it and is not stored), its configuration (resolution,
// widths), the input spec (the whole frame, gray, resized to the network's size, scaled to [-1, 1]), the
// output (a sigmoid map over the whole frame: the real gaze map divided by its maximum), training data and
// label hashes, metrics at save time and a free-form object. Loading checks the container, then every
// header field, then the tensors against the architecture, and refuses a mismatch with an InputError
// naming the file and the check. GazeEstimator runs a loaded model on frames.
#pragma once
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/nn/gaze_net.hpp"
#include "core/nn/input_spec.hpp"
#include "core/nn/model_file.hpp"

namespace gd::nn {

struct GazeModelInfo {
  GazeNetConfig config;
  InputSpec input;                                     // gaze_input_spec(config) unless read otherwise
  std::string data_hash, label_hash;                   // of the training drives and their labels
  nlohmann::json training = nlohmann::json::object();  // free-form details (epochs, gan, lambda, ...)
  nlohmann::json metrics = nlohmann::json::object();   // at save time (validation KL, CC, ...)
  nlohmann::json extra = nlohmann::json::object();
};

// The gaze network's input: the whole frame (crop 0..1), gray, resized with INTER_AREA to the
// network's W x H, normalised by "scale_shift" v * 2/255 - 1 (Pix2Pix's [-1, 1]).
InputSpec gaze_input_spec(const GazeNetConfig& config);

// The header JSON (without the tensor table), as save_gaze_model writes it.
nlohmann::json gaze_model_header(const GazeModelInfo& info);
// Writes the generator's tensors ("generator/enc1.weight", ...) atomically. Throws IoError.
void save_gaze_model(const std::filesystem::path& path, const GazeModelInfo& info, const GazeGenerator& generator);

struct GazeModel {
  GazeModelInfo info;
  std::unique_ptr<GazeGenerator> generator;
  std::string path;      // as given
  std::string identity;  // content_identity() of the file ("fnv64hex-size"): the key of its cached maps
};

// Reads and checks a gaze model; the generator runs on `pool`. Throws InputError naming the file and
// every failed check (a driving model gives "kind: expected \"gaze\" ...").
GazeModel load_gaze_model(const std::filesystem::path& path, ThreadPool& pool);
// The same from a container already read; `identity` is stored as given.
GazeModel gaze_model_from(const ModelFile& file, ThreadPool& pool, std::string identity = "");
// content_identity() of a file's bytes (the same rule as the driving models' prediction caches).
std::string file_identity(std::string_view bytes);
// Reads the file; throws InputError when it cannot.
std::string gaze_model_identity(const std::filesystem::path& path);

// Runs a gaze model on frames: each 8-bit gray or BGR frame of any size -> its estimated map, CV_32F
// H x W in [0, 1], covering the whole frame. Batches of up to `batch` frames; owns its thread pool.
// One thread at a time.
class GazeEstimator {
 public:
  explicit GazeEstimator(const std::filesystem::path& model, int threads = 1, int batch = 16);
  GazeEstimator(GazeModel model, std::unique_ptr<ThreadPool> pool, int batch = 16);

  const GazeModelInfo& info() const { return model_.info; }
  const std::string& identity() const { return model_.identity; }
  const std::string& path() const { return model_.path; }
  GazeGenerator& generator() { return *model_.generator; }
  ThreadPool& pool() { return *pool_; }  // idle between calls: callers may run their own tasks on it

  cv::Mat estimate(const cv::Mat& frame);
  // maps[i] = the estimate of frames[i] (maps is resized to frames.size()).
  void estimate(std::span<const cv::Mat> frames, std::vector<cv::Mat>& maps);
  // The normalised input of one frame: H*W floats.
  void prepare(const cv::Mat& frame, float* input) const;

 private:
  std::unique_ptr<ThreadPool> pool_;
  GazeModel model_;
  int batch_;
  FloatBuffer input_;
};

}  // namespace gd::nn
