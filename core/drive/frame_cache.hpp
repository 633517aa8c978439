// A thread-safe LRU cache of decoded images bounded by bytes, so that memory stays proportional to
// the cache and not to the drive.
#pragma once
#include <cstddef>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <unordered_map>

namespace gd {

class FrameCache {
 public:
  using Loader = std::function<cv::Mat(long)>;
  explicit FrameCache(std::size_t capacity_bytes) : capacity_(capacity_bytes) {}

  // Returns the cached image or calls `load` (outside the lock) and caches its result.
  std::shared_ptr<const cv::Mat> get(long key, const Loader& load);
  // Caches an image decoded on the way to another (a video's frames between a key frame and the
  // one asked for), unless the key is cached already.
  void put(long key, cv::Mat image);
  std::size_t bytes() const;
  std::size_t size() const;
  void clear();

 private:
  struct Entry {
    std::shared_ptr<const cv::Mat> image;
    std::list<long>::iterator order;
  };
  std::shared_ptr<const cv::Mat> insert_locked(long key, std::shared_ptr<const cv::Mat> image);
  mutable std::mutex mutex_;
  std::size_t capacity_, bytes_ = 0;
  std::list<long> lru_;  // front = most recent
  std::unordered_map<long, Entry> entries_;
};

}  // namespace gd
