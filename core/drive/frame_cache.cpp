#include "core/drive/frame_cache.hpp"

namespace gd {

static std::size_t image_bytes(const cv::Mat& m) { return m.total() * m.elemSize(); }

std::shared_ptr<const cv::Mat> FrameCache::get(long key, const Loader& load) {
  {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.order);
      return it->second.image;
    }
  }
  auto image = std::make_shared<const cv::Mat>(load(key));  // may throw; nothing is cached then
  std::lock_guard lock(mutex_);
  return insert_locked(key, std::move(image));
}

void FrameCache::put(long key, cv::Mat image) {
  std::lock_guard lock(mutex_);
  insert_locked(key, std::make_shared<const cv::Mat>(std::move(image)));
}

std::shared_ptr<const cv::Mat> FrameCache::insert_locked(long key, std::shared_ptr<const cv::Mat> image) {
  auto it = entries_.find(key);
  if (it != entries_.end()) return it->second.image;  // another thread loaded it meanwhile
  lru_.push_front(key);
  entries_[key] = {image, lru_.begin()};
  bytes_ += image_bytes(*image);
  while (bytes_ > capacity_ && lru_.size() > 1) {
    long victim = lru_.back();
    lru_.pop_back();
    auto v = entries_.find(victim);
    bytes_ -= image_bytes(*v->second.image);
    entries_.erase(v);
  }
  return image;
}

std::size_t FrameCache::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

std::size_t FrameCache::size() const {
  std::lock_guard lock(mutex_);
  return entries_.size();
}

void FrameCache::clear() {
  std::lock_guard lock(mutex_);
  entries_.clear();
  lru_.clear();
  bytes_ = 0;
}

}  // namespace gd
