// Where estimated gaze maps come from, frame by frame: the seam between the metrics (`gaze eval`, the
// TUI's stats panel, exports, training with the estimated variant) and the gaze network. Two sources: the
// maps cached in `<drive>/.gazedrop/` by `gazedrop gaze estimate` (gaze_cache.hpp, keyed by the gaze
// model's identity), and a gaze model run on demand, frame by frame. Sources never write into a drive.
#pragma once
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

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
std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::shared_ptr<SharedGazeModel>& gaze_model);
// Cached maps only: those of the model with this identity (or the newest of any model), else none.
std::unique_ptr<EstimatedGazeSource> open_cached_estimated_gaze(const Drive& drive,
                                                                const std::optional<std::string>& model_identity);

// A gaze model the user named (`option`, e.g. "--gaze-model") must be usable: a regular file that
// loads as a gaze model. Throws InputError naming the file and the reason otherwise, instead of the
// silent fallback that a dataset's own gaze_model gets.
void require_usable_gaze_model(const std::filesystem::path& path, const std::string& option);

// Which gaze model applies to a drive, decided here only: the one the user named (--gaze-model), else
// the `gaze_model` of the drive's dataset.json. A dataset's model that is not a file counts as none
// with MissingGazeModel::none (the caches serve instead), and is kept with ::kept, so that opening
// it says what is wrong (the review screen and the export show that).
enum class MissingGazeModel { none, kept };
class Dataset;
std::optional<std::filesystem::path> gaze_model_for(const std::optional<std::filesystem::path>& named,
                                                    const Dataset* dataset, MissingGazeModel missing);
// The same with the dataset's folder (nullopt: no dataset); a dataset.json that cannot be read names none.
std::optional<std::filesystem::path> gaze_model_for(const std::optional<std::filesystem::path>& named,
                                                    const std::optional<std::filesystem::path>& dataset_dir,
                                                    MissingGazeModel missing);
// The same for a drive folder, whose dataset is its parent folder when that looks like one.
std::optional<std::filesystem::path> gaze_model_for_drive(const std::filesystem::path& drive_dir,
                                                          const std::optional<std::filesystem::path>& named,
                                                          MissingGazeModel missing);

// What the estimated maps of a drive come from, for keys of caches of results computed from them: the
// identity of `gaze_model` (else the drive's dataset's, gaze_model_for_drive()), else that of the newest cache, else
// "none".
std::string estimated_gaze_identity(const Drive& drive, const std::optional<std::filesystem::path>& gaze_model);

// Estimated maps shared by threads (PreparedFrames decodes on two; the TUI's prediction worker): one
// source per drive, opened on first use, each used under a lock. `model_identity` names the cache to
// read (frames without a cached map get none, which the estimated variant replaces by the centre blob);
// else `gaze_model`, when given, is used as open_estimated_gaze() does (its cache, else run on the
// frames); with neither, each drive's dataset's (gaze_model_for_drive()) is (its cache, else run), else the newest
// cache.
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
