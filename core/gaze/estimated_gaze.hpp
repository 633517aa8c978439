// Where estimated gaze maps come from, frame by frame: the seam between the metrics (`gaze eval`, the
// TUI's stats panel, exports, training with the estimated variant) and the gaze network. Two sources: the
// maps cached in `<drive>/.gazedrop/` by `gazedrop gaze estimate` (gaze_cache.hpp, keyed by the gaze
// model's identity), and a gaze model run on demand, frame by frame. Sources never write into a drive.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/drive/drive.hpp"

namespace gd {

namespace nn {
class GazeEstimator;
}

class EstimatedGazeSource {
 public:
  virtual ~EstimatedGazeSource() = default;
  // The frame's estimated map (one channel, finite, >= 0, any size: the metrics resize it), or none.
  // May throw InputError naming the file when a cached map exists but cannot be read.
  virtual std::optional<cv::Mat> map(long frame) = 0;
  // Whether any frame can have a map (false: callers may skip asking frame by frame).
  virtual bool available() const = 0;
  // For messages: where the maps come from, or why there are none.
  virtual std::string description() const = 0;
};

// A source without maps, carrying the reason.
class NoEstimatedGaze final : public EstimatedGazeSource {
 public:
  explicit NoEstimatedGaze(std::string reason) : reason_(std::move(reason)) {}
  std::optional<cv::Mat> map(long) override { return std::nullopt; }
  bool available() const override { return false; }
  std::string description() const override { return reason_; }

 private:
  std::string reason_;
};

// A gaze model file read once for many drives: its identity is hashed once and, when drives without
// a cache need it, one estimator is built and shared by them, so that a dataset of N drives reads
// and builds the model once, not N times. Not thread safe, as the sources it feeds.
class SharedGazeModel {
 public:
  explicit SharedGazeModel(std::filesystem::path path);
  ~SharedGazeModel();
  const std::filesystem::path& path() const { return path_; }
  // The model's content identity, or nullopt when the file cannot be read (error() says why).
  const std::optional<std::string>& identity() const { return identity_; }
  const std::string& error() const { return error_; }
  // The estimator, built on the first call; nullptr when the model is refused (error() says why;
  // its identity still names the caches that drives may have).
  std::shared_ptr<nn::GazeEstimator> estimator();

 private:
  std::filesystem::path path_;
  std::optional<std::string> identity_;
  std::string error_;
  std::shared_ptr<nn::GazeEstimator> estimator_;
};

// The estimated gaze of a drive: the maps cached in `<drive>/.gazedrop/` for `gaze_model` (or the newest
// cache of any model when none is named), else maps computed by running `gaze_model` on each frame
// asked for (the last 32 are kept). A NoEstimatedGaze says why when there is neither (no cache and no
// model, or a model file that is refused). Not thread safe: one source per thread. The source keeps no
// reference to `drive` (it may move).
std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::optional<std::filesystem::path>& gaze_model);
// The same with a model shared by several drives' sources (nullptr: no model named).
std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive, const std::shared_ptr<SharedGazeModel>& gaze_model);
// Cached maps only: those of the model with this identity (or the newest of any model), else none.
std::unique_ptr<EstimatedGazeSource> open_cached_estimated_gaze(const Drive& drive,
                                                                const std::optional<std::string>& model_identity);

// The gaze_model named by the dataset.json of the drive's parent folder, when it names one that exists.
std::optional<std::filesystem::path> dataset_gaze_model(const std::filesystem::path& drive_dir);

// What the estimated maps of a drive come from, for keys of caches of results computed from them: the
// identity of `gaze_model` (else the drive's dataset_gaze_model()), else that of the newest cache, else
// "none".
std::string estimated_gaze_identity(const Drive& drive, const std::optional<std::filesystem::path>& gaze_model);

// Estimated maps shared by threads (PreparedFrames decodes on two; the TUI's prediction worker): one
// source per drive, opened on first use, each used under a lock. `model_identity` names the cache to
// read (frames without a cached map get none, which the estimated variant replaces by the centre blob);
// else `gaze_model`, when given, is used as open_estimated_gaze() does (its cache, else run on the
// frames); with neither, each drive's dataset_gaze_model() is (its cache, else run), else the newest cache.
class SharedEstimatedGaze {
 public:
  SharedEstimatedGaze(std::optional<std::string> model_identity, std::optional<std::filesystem::path> gaze_model);
  ~SharedEstimatedGaze();
  // CV_32F, or empty when the frame has no estimate.
  cv::Mat map(const Drive& drive, long frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For training and evaluating with the estimated variant from cached maps: the identity of the gaze model
// whose maps are cached for every drive: the named model's, else the newest cache common to all drives.
// Throws InputError naming the drives without such a cache and the command that makes them
// (`gazedrop gaze estimate <dataset> --model GAZEMODEL`).
std::string require_cached_estimates(const std::vector<std::filesystem::path>& drive_dirs,
                                     const std::optional<std::filesystem::path>& gaze_model,
                                     const std::filesystem::path& dataset);

}  // namespace gd
