// The one writer of drive folders (format 1): the simulator, the importers and the test fixtures
// all write through it, so every drive on disk has the same shape.
#pragma once
#include <filesystem>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/drive/drive.hpp"

namespace cv {
class VideoWriter;
}

namespace gd {

class DriveWriter {
 public:
  // Creates `dir`. A non-empty folder is refused (InputError) unless `force`, which replaces the
  // drive files inside it -- but never the user's labels (labels.json, labels.journal), and never
  // while an editor holds the drive's lock: both are refused too, before anything is removed.
  // `meta.frame_count` is set by finish().
  DriveWriter(std::filesystem::path dir, DriveMeta meta, bool force = false);
  ~DriveWriter();

  void set_png_compression(int level) { png_compression_ = level; }
  // zlib strategy for PNG (cv::IMWRITE_PNG_STRATEGY_*); -1 = OpenCV's default. RLE suits flat
  // synthetic images: about as small as level 9's default and ten times faster.
  void set_png_strategy(int strategy) { png_strategy_ = strategy; }
  // Adds the next frame; `image` must be width x height, 8-bit gray or BGR (ignored for frames "none").
  void add_frame(const FrameRow& row, const cv::Mat& image);
  // Adds the next frame from an existing encoded file of the drive's kind (hard-linked when possible).
  void add_frame_file(const FrameRow& row, const std::filesystem::path& source);
  void add_frame_row(const FrameRow& row);  // for frames "none" and "video"
  // For frames "video": the video, hard-linked (else copied) into the drive as `name`.
  void set_video_file(const std::filesystem::path& source, const std::string& name);
  void set_gaze(std::vector<GazeSample> samples);
  void set_recovery_column(bool on) { recovery_column_ = on; }

  // Writes frames.csv, gaze.csv and, last, drive.json, so that a crash leaves no valid-looking drive.
  // A writer destroyed before finish() removes the folder if it made it.
  void finish();

 private:
  std::filesystem::path dir_;
  DriveMeta meta_;
  std::vector<FrameRow> rows_;
  std::unique_ptr<cv::VideoWriter> video_writer_;
  void add_video_frame(const FrameRow& row, const cv::Mat& image);
  std::vector<GazeSample> gaze_;
  bool has_gaze_ = false;
  bool recovery_column_ = true;
  bool created_ = false, finished_ = false;
  int png_compression_ = 6, png_strategy_ = -1, jpeg_quality_ = 92;
};

// Serialisers shared by the writer and by editors that replace one file (e.g. `import gaze`).
std::string frames_csv_text(const std::vector<FrameRow>& rows, bool recovery_column);
std::string gaze_csv_text(const std::vector<GazeSample>& samples);
nlohmann::ordered_json drive_json(const DriveMeta& meta);
// Replaces drive.json / gaze.csv of an existing drive atomically.
void write_drive_json(const std::filesystem::path& dir, const DriveMeta& meta);
void write_gaze_csv(const std::filesystem::path& dir, const std::vector<GazeSample>& samples);

}  // namespace gd
