// Random access to the frames of a video (docs/drive-format.md, "Video drives"). Stepping forward
// decodes the next frame; a jump seeks to a key frame before the target and decodes forward, and
// the frame returned is checked against the index by its presentation time, never taken from the
// container's frame counter (which is wrong for variable frame rates). A few decoders are kept, so
// that a worker scanning the drive and a reviewer jumping around do not seek each other's decoder.
#pragma once
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/drive/video_index.hpp"
#include "core/util/problem.hpp"

namespace gd {

class VideoFrames {
 public:
  VideoFrames(std::filesystem::path video, VideoIndex index, int decoders = 2);

  const VideoIndex& index() const { return index_; }
  const std::filesystem::path& path() const { return path_; }
  // Frame n (8-bit BGR) decoded; thread safe. Throws InputError naming the video and the frame
  // when it cannot be decoded or the decoder cannot be brought to it.
  // `passed`, when given, receives the frames decoded on the way to n (at most kPassedKept before
  // it), so that stepping back from n after a jump finds them cached.
  static constexpr long kPassedKept = 8;  // each costs a colour conversion on the jump
  cv::Mat frame(long n, const std::function<void(long, cv::Mat)>& passed = {});

  // How the last frame() got there (for tests and the benchmark).
  struct Stats {
    long seeks = 0, decoded = 0, reopens = 0;
  };
  Stats stats() const;

 private:
  struct Decoder {
    cv::VideoCapture cap;
    long at = -1;        // the frame the last grab() decoded; -1 before the first
    long returned = -1;  // the last frame frame() gave out from this decoder
    bool busy = false;
    long last_use = 0;
  };
  // Whether n is d's frame or after it in the same GOP: reached by decoding forward, no seek.
  bool reaches_by_stepping(const Decoder& d, long n) const;
  long cost(const Decoder& d, long n) const;  // frames to decode to reach n from where d is
  cv::Mat decode(Decoder& d, long n, const std::function<void(long, cv::Mat)>& passed);
  void reopen(Decoder& d);
  bool grab_next(Decoder& d, bool* decoded = nullptr);
  std::filesystem::path path_;
  VideoIndex index_;
  mutable std::mutex mutex_;
  std::condition_variable idle_;
  std::vector<std::unique_ptr<Decoder>> decoders_;
  long uses_ = 0;
  Stats stats_;
};

}  // namespace gd

namespace gd {

// A drive's video opened on first use: the index is read from the cache or built then (which
// decodes the whole file once), and an error is kept and given again rather than retried per frame.
class DriveVideo {
 public:
  // `index`: one already read from the cache (the drive reader checks it at open).
  DriveVideo(std::filesystem::path video, std::filesystem::path cache_dir, std::optional<VideoIndex> index = {});
  const std::filesystem::path& path() const { return video_; }
  VideoFrames& frames();  // throws InputError
  bool opened() const;    // whether frames() has been reached (and succeeded)

 private:
  std::filesystem::path video_, cache_dir_;
  mutable std::mutex mutex_;
  std::unique_ptr<VideoFrames> frames_;
  std::optional<Problems> error_;
};

}  // namespace gd
