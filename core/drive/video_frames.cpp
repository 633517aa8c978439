#include "core/drive/video_frames.hpp"

#include <algorithm>
#include <cmath>

#include "core/util/format.hpp"
#include "core/util/problem.hpp"

namespace gd {

VideoFrames::VideoFrames(std::filesystem::path video, VideoIndex index, int decoders)
    : path_(std::move(video)), index_(std::move(index)) {
  for (int i = 0; i < std::max(1, decoders); ++i) decoders_.push_back(std::make_unique<Decoder>());
}

VideoFrames::Stats VideoFrames::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

bool VideoFrames::reaches_by_stepping(const Decoder& d, long n) const {
  return d.at >= 0 && n >= d.at && index_.next_key_after(d.at) > n;
}

long VideoFrames::cost(const Decoder& d, long n) const {
  // Forward within the same GOP costs the frames in between; anything else a seek, which decodes
  // from the key frame at or before n.
  if (reaches_by_stepping(d, n)) return n - d.at;
  auto it = std::upper_bound(index_.keys.begin(), index_.keys.end(), n);
  const long key = it == index_.keys.begin() ? 0 : *(it - 1);
  return n - key + 1 + 2;  // + the seek itself, worth a couple of frames
}

cv::Mat VideoFrames::frame(long n, const std::function<void(long, cv::Mat)>& passed) {
  if (n < 0 || n >= index_.frame_count())
    throw InputError(path_.string(), 0, "frame " + std::to_string(n),
                     "expected a frame from 0 to " + std::to_string(index_.frame_count() - 1) + " (the video has " +
                         std::to_string(index_.frame_count()) + " frames)");
  std::unique_lock lock(mutex_);
  Decoder* best = nullptr;
  idle_.wait(lock, [&] {
    best = nullptr;
    for (auto& d : decoders_) {
      if (d->busy) continue;
      if (!best || cost(*d, n) < cost(*best, n) || (cost(*d, n) == cost(*best, n) && d->last_use < best->last_use))
        best = d.get();
    }
    return best != nullptr;
  });
  best->busy = true;
  best->last_use = ++uses_;
  lock.unlock();
  cv::Mat out;
  try {
    out = decode(*best, n, passed);
  } catch (...) {
    lock.lock();
    best->busy = false;
    best->at = -1;
    idle_.notify_one();
    throw;
  }
  lock.lock();
  best->busy = false;
  idle_.notify_one();
  return out;
}

void VideoFrames::reopen(Decoder& d) {
  d.cap.release();
  d.at = -1;
  if (!d.cap.open(path_.string(), cv::CAP_FFMPEG) || !d.cap.isOpened())
    throw InputError(path_.string(), 0, "", "cannot open the video again (was it replaced or removed?)");
  std::lock_guard lock(mutex_);
  ++stats_.reopens;
}

// Decodes one frame and checks that it is the one after d.at: false when nothing was decoded (d.at
// unchanged) or another frame came (d.at is that frame, or -1 for a time the index does not know).
bool VideoFrames::grab_next(Decoder& d, bool* decoded) {
  if (decoded) *decoded = false;
  if (!d.cap.grab()) return false;
  if (decoded) *decoded = true;
  const long want = d.at + 1;
  // The frames the decoder gives out at the end have no time: counted, not looked up.
  const long got = want >= index_.timed_frames ? want : index_.frame_at_pts(d.cap.get(cv::CAP_PROP_POS_MSEC));
  d.at = got;  // -1: a time the index does not know
  {
    std::lock_guard lock(mutex_);
    ++stats_.decoded;
  }
  return got == want;
}

cv::Mat VideoFrames::decode(Decoder& d, long n, const std::function<void(long, cv::Mat)>& passed) {
  const std::string where = "frame " + std::to_string(n);
  if (!d.cap.isOpened()) reopen(d);
  if (!reaches_by_stepping(d, n)) {
    // Seek by time, a little before the target: OpenCV turns the time into a frame number at the
    // container's rate and decodes from the key frame before it; the times read back then say
    // which frame the decoder is really at.
    double back_ms = 0;
    for (int attempt = 0;; ++attempt) {
      {
        std::lock_guard lock(mutex_);
        ++stats_.seeks;
      }
      // Land on the key frame before n, or kPassedKept frames before n when the key frame is
      // farther: FFmpeg decodes from the key frame either way, and the frames from the landing on
      // are handed to `passed` for stepping back.
      auto key = std::upper_bound(index_.keys.begin(), index_.keys.end(), n);
      const long landing = std::max(key == index_.keys.begin() ? 0L : *(key - 1), n - kPassedKept);
      const double target =
          std::max(0.0, index_.pts_ms[static_cast<std::size_t>(landing)] - index_.pts_ms.front() - back_ms);
      const double fps = index_.container_fps > 0 ? index_.container_fps : 25;
      const double pos = std::round(target * fps / 1000.0);
      if (attempt >= 4 || pos <= 0) {
        reopen(d);  // from the start: always right, slow only for a far frame of a broken file
        break;
      }
      d.cap.set(cv::CAP_PROP_POS_FRAMES, pos);
      if (!d.cap.grab()) {
        reopen(d);
        break;
      }
      long got = index_.frame_at_pts(d.cap.get(cv::CAP_PROP_POS_MSEC));
      {
        std::lock_guard lock(mutex_);
        ++stats_.decoded;
      }
      // A time of 0 after a seek forward is also what an untimed end frame reads: not trusted.
      if (got == 0) got = -1;
      if (got >= 0 && got <= n) {
        d.at = got;
        // Far before the target (the container's rate is not the frames' rate): seek again, nearer.
        if (n - got > 64 && attempt < 3) {
          back_ms = -(index_.pts_ms[static_cast<std::size_t>(n)] - index_.pts_ms[static_cast<std::size_t>(got)]) / 2;
          continue;
        }
        break;
      }
      // Past the target, or a time the index does not know: seek earlier.
      back_ms = std::max(1000.0, back_ms * 4);
    }
  }
  while (d.at < n) {
    // A frame passed on the way: kept for stepping back (a backward step in a long GOP would
    // otherwise decode from the key frame again).
    if (passed && d.at >= 0 && d.at != d.returned && n - d.at <= kPassedKept) {
      cv::Mat m;
      if (d.cap.retrieve(m) && !m.empty()) passed(d.at, m.clone());
    }
    const long before = d.at;
    bool decoded = false;
    if (!grab_next(d, &decoded)) {
      const long got = d.at;
      d.at = -1;
      throw InputError(path_.string(), 0, where,
                       !decoded  ? "cannot decode the frame (the file ended or changed since it was indexed)"
                       : got < 0 ? "the frame after " + std::to_string(before) +
                                       " has a time the index does not know (the file changed since it was indexed?)"
                                 : "the decoder went from frame " + std::to_string(before) + " to frame " +
                                       std::to_string(got) + ", not the next (the file changed since it was indexed?)");
    }
  }
  cv::Mat out;
  if (d.at != n || !d.cap.retrieve(out) || out.empty()) {
    d.at = -1;
    throw InputError(path_.string(), 0, where, "cannot decode the frame");
  }
  if (out.depth() != CV_8U) out.convertTo(out, CV_8U);
  d.returned = n;
  return out;
}

}  // namespace gd

namespace gd {

DriveVideo::DriveVideo(std::filesystem::path video, std::filesystem::path cache_dir, std::optional<VideoIndex> index)
    : video_(std::move(video)), cache_dir_(std::move(cache_dir)) {
  if (index) frames_ = std::make_unique<VideoFrames>(video_, std::move(*index));
}

VideoFrames& DriveVideo::frames() {
  std::lock_guard lock(mutex_);
  if (frames_) return *frames_;
  if (error_) throw InputError(*error_);
  try {
    frames_ = std::make_unique<VideoFrames>(video_, load_or_build_video_index(video_, cache_dir_));
  } catch (const InputError& e) {
    error_ = e.problems();
    throw;
  }
  return *frames_;
}

bool DriveVideo::opened() const {
  std::lock_guard lock(mutex_);
  return frames_ != nullptr;
}

}  // namespace gd
