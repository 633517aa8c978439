#include "core/input/frame_set.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include "core/util/huge_pages.hpp"

namespace gd {

const char* to_string(SampleSplit s) {
  return s == SampleSplit::train ? "train" : s == SampleSplit::val ? "val" : "test";
}
const char* to_string(NetworkKind n) { return n == NetworkKind::follow ? "follow" : "overtake"; }

long excluded_frame_count(const std::vector<DriveInput>& drives) {
  long n = 0;
  for (const auto& d : drives)
    for (long f = 0; f < d.drive->frame_count(); ++f) n += in_segment(d.segments, f, SegmentKind::exclude);
  return n;
}

std::vector<FrameRef> enumerate_frames(const std::vector<DriveInput>& drives, const FrameSetOptions& o) {
  // A seen track with several drives holds out its last drive (by folder name) for validation.
  std::map<std::string, std::vector<int>> seen_tracks;
  for (int i = 0; i < static_cast<int>(drives.size()); ++i)
    if (drives[static_cast<std::size_t>(i)].track_split == TrackSplit::seen &&
        !drives[static_cast<std::size_t>(i)].train_only)
      seen_tracks[drives[static_cast<std::size_t>(i)].drive->meta().track].push_back(i);
  std::vector<bool> held_out(drives.size(), false);
  std::vector<bool> single(drives.size(), false);
  for (auto& [track, idx] : seen_tracks) {
    std::sort(idx.begin(), idx.end(), [&](int a, int b) {
      return drives[static_cast<std::size_t>(a)].drive->folder_name() <
             drives[static_cast<std::size_t>(b)].drive->folder_name();
    });
    if (idx.size() >= 2)
      held_out[static_cast<std::size_t>(idx.back())] = true;
    else
      single[static_cast<std::size_t>(idx.front())] = true;
  }
  std::vector<FrameRef> out;
  for (int i = 0; i < static_cast<int>(drives.size()); ++i) {
    const DriveInput& d = drives[static_cast<std::size_t>(i)];
    if (!d.drive->has_images()) continue;  // nothing to learn from or predict on (callers say so once)
    const long n = d.drive->frame_count();
    const long val_start =
        single[static_cast<std::size_t>(i)] ? n - static_cast<long>(std::ceil(o.val_fraction * n)) : n;
    for (long f = 0; f < n; ++f) {
      if (in_segment(d.segments, f, SegmentKind::exclude)) continue;
      const FrameRow& row = d.drive->frames()[static_cast<std::size_t>(f)];
      FrameRef r;
      r.drive = i;
      r.frame = f;
      r.steering = static_cast<float>(row.steering);
      r.recovery = row.recovery;
      r.network = in_segment(d.segments, f, SegmentKind::overtake) ? NetworkKind::overtake : NetworkKind::follow;
      if (d.train_only)
        r.split = SampleSplit::train;
      else if (d.track_split == TrackSplit::unseen)
        r.split = SampleSplit::test;
      else if (held_out[static_cast<std::size_t>(i)] || f >= val_start)
        r.split = SampleSplit::val;
      else
        r.split = SampleSplit::train;
      r.key = static_cast<std::uint32_t>(out.size());
      out.push_back(r);
    }
  }
  return out;
}

FrameSetCounts count_frames(const std::vector<FrameRef>& refs, long excluded) {
  FrameSetCounts c;
  c.excluded = excluded;
  for (const auto& r : refs) {
    ++c.frames[static_cast<int>(r.split)][static_cast<int>(r.network)];
    c.recovery += r.recovery;
  }
  return c;
}

void PreparedFrames::store_map(const cv::Mat& map, std::uint8_t* out) {
  double mx = 0;
  cv::minMaxLoc(map, nullptr, &mx);
  cv::Mat m8(map.rows, map.cols, CV_8U, out);
  map.convertTo(m8, CV_8U, mx > 0 ? 255.0 / mx : 0.0);
}

PreparedFrames PreparedFrames::single(const nn::InputSpec& spec, const cv::Mat& frame, const FrameGaze& gaze,
                                      FrameRef ref) {
  PreparedFrames p;
  p.spec_ = spec;
  const cv::Mat img = nn::prepare_image(frame, spec);
  p.images_.assign(img.datastart, img.dataend);
  p.has_maps_ = !gaze.map.empty();
  if (p.has_maps_) {
    p.maps_.resize(p.map_bytes());
    store_map(gaze.map, p.maps_.data());
  }
  p.fallback_.push_back(gaze.fallback);
  p.refs_.push_back(ref);
  return p;
}

long PreparedFrames::fallback_count() const {
  return static_cast<long>(std::count(fallback_.begin(), fallback_.end(), true));
}

std::vector<std::size_t> PreparedFrames::select(SampleSplit split, NetworkKind network) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < refs_.size(); ++i)
    if (refs_[i].split == split && refs_[i].network == network) out.push_back(i);
  return out;
}

PreparedFrames PreparedFrames::build(const std::vector<DriveInput>& drives, std::vector<FrameRef> refs,
                                     const nn::InputSpec& spec, const GazeProvider& gaze, Problems& problems,
                                     const ProgressFn& progress, const std::atomic<bool>* cancel, int threads) {
  PreparedFrames p;
  p.spec_ = spec;
  p.has_maps_ = gaze.variant() != nn::DropoutVariant::uniform;
  const std::size_t n = refs.size();
  assign_zeros_on_huge_pages(p.images_, n * p.image_bytes());
  if (p.has_maps_) assign_zeros_on_huge_pages(p.maps_, n * p.map_bytes());
  std::vector<char> ok(n, 1), fallback(n, 0);
  std::atomic<long> done{0};
  std::mutex problems_mutex;
  std::vector<std::string> first_error(1);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < n;) {
      if (cancel && *cancel) return;
      const FrameRef& r = refs[i];
      const Drive& d = *drives[static_cast<std::size_t>(r.drive)].drive;
      try {
        cv::Mat img = nn::prepare_image(*d.image(r.frame), spec);
        std::copy(img.datastart, img.dataend, p.images_.begin() + static_cast<std::ptrdiff_t>(i * p.image_bytes()));
        if (p.has_maps_) {
          FrameGaze g = gaze.for_frame(d, r.frame);
          fallback[i] = g.fallback;
          store_map(g.map, p.maps_.data() + i * p.map_bytes());
        }
      } catch (const InputError& e) {
        ok[i] = 0;
        std::lock_guard lock(problems_mutex);
        for (auto pr : e.problems().items()) {
          pr.severity = Severity::warning;
          pr.message += " (frame skipped)";
          problems.add(pr);
        }
      }
      long k = ++done;
      if (progress && (k % 64 == 0 || k == static_cast<long>(n))) {
        std::lock_guard lock(problems_mutex);
        progress(k, static_cast<long>(n));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (cancel && *cancel) return p;
  // Compact away the frames that failed.
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    if (w != i) {
      refs[w] = refs[i];
      std::copy_n(p.images_.begin() + static_cast<std::ptrdiff_t>(i * p.image_bytes()), p.image_bytes(),
                  p.images_.begin() + static_cast<std::ptrdiff_t>(w * p.image_bytes()));
      if (p.has_maps_)
        std::copy_n(p.maps_.begin() + static_cast<std::ptrdiff_t>(i * p.map_bytes()), p.map_bytes(),
                    p.maps_.begin() + static_cast<std::ptrdiff_t>(w * p.map_bytes()));
    }
    p.fallback_.push_back(fallback[i]);
    ++w;
  }
  refs.resize(w);
  p.images_.resize(w * p.image_bytes());
  if (p.has_maps_) p.maps_.resize(w * p.map_bytes());
  p.refs_ = std::move(refs);
  return p;
}

}  // namespace gd
