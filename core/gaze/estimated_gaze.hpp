// Where estimated gaze maps come from, frame by frame: the seam between the metrics (`gaze eval`, the
// TUI's stats panel, exports) and the gaze network. The gaze network (issue 9) adds the sources that
// read a drive's cache `<drive>/.gazedrop/` (maps keyed by the gaze model's hash) and that run a gaze
// model; it changes open_estimated_gaze() and nothing that calls it. Sources never write into a drive.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "core/drive/drive.hpp"

namespace gd {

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

// The estimated gaze of a drive: the maps cached in `<drive>/.gazedrop/` for `gaze_model` (or for any
// model when none is named), else maps computed by running `gaze_model`. Until the gaze network exists
// this returns a NoEstimatedGaze saying so.
std::unique_ptr<EstimatedGazeSource> open_estimated_gaze(const Drive& drive,
                                                         const std::optional<std::filesystem::path>& gaze_model);

}  // namespace gd
