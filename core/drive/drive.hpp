// A recorded drive (folder format 1, docs/drive-format.md): metadata, the per-frame table, raw gaze
// samples, and images decoded on demand through a bounded cache. Opening stats files; it decodes no image.
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/util/problem.hpp"

namespace gd {

class FrameCache;
class DriveVideo;
class VideoFrames;
struct VideoIndex;

// The largest values drive.json may claim (docs/drive-format.md): checked before anything is sized
// by them.
inline constexpr long max_frame_count = 100'000'000;  // 115 days at 10 fps
inline constexpr int max_image_side = 16384;          // width and height, pixels
inline constexpr double max_fps = 1000;
inline constexpr double max_gaze_rate_hz = 100000;

enum class FrameKind { png, jpg, video, none };

// What Drive::open does with a frame whose row of frames.csv or whose image file is bad
// (docs/drive-format.md, "Bad frames"): refuse the whole drive (the headless commands), or keep the
// frame as a placeholder marked bad (the review TUI), so that frame numbers keep matching the rows.
enum class BadFrames { refuse, keep };
const char* to_string(FrameKind k);

struct GazeInfo {
  double rate_hz = 0;
  std::string device;
  std::string pairing = "recorded";  // "recorded" | "synthetic"
};

struct DriveMeta {
  std::string name, track, source;
  double fps = 0;
  long frame_count = 0;
  int width = 0, height = 0;
  FrameKind frames = FrameKind::png;
  std::string video;  // frames "video": the file, relative to the drive folder
  std::string steering_unit = "deg";
  std::optional<GazeInfo> gaze;
  nlohmann::json extra = nlohmann::json::object();  // keys we do not know, kept on rewrite
};

// One row of frames.csv; the frame index is the row's position.
struct FrameRow {
  double t = 0;         // seconds, strictly increasing
  double steering = 0;  // road-wheel angle, degrees, positive = right
  double speed = 0;     // m/s
  bool overtake_button = false;
  bool recovery = false;
  bool placeholder = false;  // a bad row kept by BadFrames::keep: its values are not the file's
};

// One row of gaze.csv. x, y in [0,1] of the frame, origin top-left; NaN when invalid.
struct GazeSample {
  double t = 0;
  float x = 0, y = 0;
  bool valid = false;
};

class Drive {
 public:
  // Reads and validates the folder. Warnings go to `problems`; errors are collected there too and
  // then thrown together as one InputError, so the user sees every problem at once.
  static Drive open(const std::filesystem::path& dir, Problems& problems, std::size_t cache_bytes = 64u << 20);
  // The same; with BadFrames::keep the problems of single frames are warnings, and those frames are
  // kept (bad_frames()); what concerns the whole drive (drive.json, the row count) still throws.
  static Drive open(const std::filesystem::path& dir, Problems& problems, BadFrames bad,
                    std::size_t cache_bytes = 64u << 20);
  // A drive of no frames at `dir`, for a folder that could not be opened (the review TUI lists it).
  static Drive unopened(const std::filesystem::path& dir);

  const std::filesystem::path& path() const { return dir_; }
  std::string folder_name() const;
  const DriveMeta& meta() const { return meta_; }
  const std::vector<FrameRow>& frames() const { return rows_; }
  long frame_count() const { return static_cast<long>(rows_.size()); }
  bool has_images() const { return meta_.frames != FrameKind::none; }
  bool has_recovery_column() const { return has_recovery_column_; }
  double duration() const;

  const std::vector<GazeSample>& gaze() const { return gaze_; }
  bool has_recorded_gaze_map(long frame) const;
  std::size_t recorded_gaze_map_count() const;

  // The frame's image file; for a video drive, the video.
  std::filesystem::path frame_path(long frame) const;
  bool is_video() const { return meta_.frames == FrameKind::video; }
  // A video drive's frames, its index read from .gazedrop/ or built on this first call (which
  // decodes the whole video once). Throws InputError naming the video.
  VideoFrames& video_frames() const;
  // The video's index when it is known without decoding (cached, or built already); else null.
  const VideoIndex* video_index_if_known() const;
  std::filesystem::path gaze_map_path(long frame) const;

  // The decoded frame (8-bit, gray or BGR) through the LRU cache; thread safe. Throws InputError
  // naming the file when it cannot be decoded or its size differs from drive.json.
  std::shared_ptr<const cv::Mat> image(long frame) const;
  // The frame's row index for a time: the last frame with t <= time (0 before the start).
  long frame_at_time(double time) const;

  // The frames kept bad by BadFrames::keep, each with its first problem (file, line, field; an
  // error of that frame, though the drive's Problems have it as a warning).
  const std::map<long, Problem>& bad_frames() const { return bad_; }
  const Problem* bad_frame(long frame) const;

 private:
  friend class DriveReader;
  std::filesystem::path dir_;
  DriveMeta meta_;
  std::vector<FrameRow> rows_;
  bool has_recovery_column_ = false;
  std::vector<GazeSample> gaze_;
  std::vector<bool> gaze_map_frames_;  // recorded gaze_maps/NNNNNN.png present, per frame
  std::shared_ptr<FrameCache> cache_;
  std::shared_ptr<DriveVideo> video_;
  std::map<long, Problem> bad_;
};

// How the drive's steering (always road-wheel degrees) came from what the recording held, from
// drive.json's import block: "Udacity s x 25", "CARLA steer x 70", "rad x 57.2958", "derived from
// the course"; empty when it was recorded in degrees (the simulator) or the block does not say.
std::string steering_origin(const DriveMeta& meta);

// The folder's own name, also for "dir/" and "dir/." (a drive's name: Drive::folder_name, importers).
std::string folder_name_of(const std::filesystem::path& dir);

// "000042" for frame 42: the six-digit names of frames/ and gaze_maps/.
std::string frame_file_stem(long frame);

}  // namespace gd
