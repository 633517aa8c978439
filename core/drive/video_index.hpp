// The index of a drive's video (docs/drive-format.md, "Video drives"): every frame's presentation
// time and where the key frames are, from one pass over the file, so that a frame can be found by
// seeking to a key frame before it and checking the times of the frames decoded after it. It is
// cached in the drive's .gazedrop/, keyed by the video's name, size and modification time.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace gd {

struct VideoIndex {
  int width = 0, height = 0;
  double container_fps = 0;    // what the container says; the frames' times are in pts_ms
  std::vector<double> pts_ms;  // presentation time of frame i (ms from the stream's start), increasing
  std::vector<long> keys;      // key frames' positions in decode order, for choosing where to seek
  // Frames [timed_frames, frame_count) came out of the decoder at the end of the file without a
  // time (the frames a B-frame decoder holds back); their pts_ms are extrapolated, and they are
  // found by counting from a frame before them.
  long timed_frames = 0;
  long frame_count() const { return static_cast<long>(pts_ms.size()); }
  // The frame whose time is `ms` (within a quarter of the gap to its neighbours), or -1.
  long frame_at_pts(double ms) const;
  // The first key frame after `frame`, or frame_count() when there is none.
  long next_key_after(long frame) const;
};

// The file a cache entry belongs to: a cached index is used only while these are unchanged.
struct VideoStamp {
  std::string name;
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  bool operator==(const VideoStamp&) const = default;
};
VideoStamp video_stamp(const std::filesystem::path& video);

// Decodes the whole video once (without colour conversion) and reads its packets once. Throws
// InputError naming the file when it is not a regular file, cannot be opened by OpenCV's FFmpeg
// backend, holds no frame, or its frames' times do not increase. `progress(done, estimated_total)`
// is called every 256 frames.
VideoIndex build_video_index(const std::filesystem::path& video, const std::function<void(long, long)>& progress = {});

// The cache file's bytes, and back (nothing when the bytes are not a whole index of this stamp).
std::string video_index_bytes(const VideoIndex& index, const VideoStamp& stamp);
std::optional<VideoIndex> parse_video_index(std::string_view bytes, const VideoStamp& stamp);

// The cached index of `video` in `cache_dir` when it is current, else a new one, written to the
// cache when the folder can be written (a read-only drive still works, building it each time).
// The cached index of `video` when it is current (its stamp matches and it parses), else nothing.
std::optional<VideoIndex> read_cached_video_index(const std::filesystem::path& video,
                                                  const std::filesystem::path& cache_dir);
// Writes the index of `video` to the cache when the folder can be written; false when it could not.
bool save_video_index(const std::filesystem::path& video, const std::filesystem::path& cache_dir,
                      const VideoIndex& index);
VideoIndex load_or_build_video_index(const std::filesystem::path& video, const std::filesystem::path& cache_dir,
                                     const std::function<void(long, long)>& progress = {});
std::filesystem::path video_index_cache_path(const std::filesystem::path& cache_dir);

}  // namespace gd
