#include "core/drive/video_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/videoio.hpp>

#include "core/drive/drive.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"
#include "core/util/hash.hpp"
#include "core/util/problem.hpp"

namespace gd {

namespace fs = std::filesystem;

long VideoIndex::frame_at_pts(double ms) const {
  auto it = std::lower_bound(pts_ms.begin(), pts_ms.end(), ms);
  long best = -1;
  double best_d = INFINITY;
  for (auto c : {it - 1, it}) {
    if (c < pts_ms.begin() || c >= pts_ms.end()) continue;
    if (double d = std::abs(*c - ms); d < best_d) best_d = d, best = static_cast<long>(c - pts_ms.begin());
  }
  if (best < 0) return -1;
  // A quarter of the gap to the nearer neighbour: times read back from the decoder are the index's
  // own numbers, so anything farther is another frame or a timestamp the index never saw.
  double gap = INFINITY;
  auto i = static_cast<std::size_t>(best);
  if (i > 0) gap = std::min(gap, pts_ms[i] - pts_ms[i - 1]);
  if (i + 1 < pts_ms.size()) gap = std::min(gap, pts_ms[i + 1] - pts_ms[i]);
  return best_d <= (std::isfinite(gap) ? gap / 4 : 1.0) ? best : -1;
}

long VideoIndex::next_key_after(long frame) const {
  auto it = std::upper_bound(keys.begin(), keys.end(), frame);
  return it == keys.end() ? frame_count() : *it;
}

VideoStamp video_stamp(const fs::path& video) {
  VideoStamp s;
  s.name = video.filename().string();
  std::error_code ec;
  s.size = fs::file_size(video, ec);
  if (ec) s.size = 0;
  auto t = fs::last_write_time(video, ec);
  s.mtime_ns = ec ? 0 : static_cast<std::int64_t>(t.time_since_epoch().count());
  return s;
}

static void check_regular(const fs::path& video) {
  std::error_code ec;
  auto st = fs::status(video, ec);
  if (ec || !fs::exists(st)) throw InputError(video.string(), 0, "", "video not found");
  if (!fs::is_regular_file(st))
    throw InputError(video.string(), 0, "", "expected a regular file, found a FIFO, device or folder");
}

VideoIndex build_video_index(const fs::path& video, const std::function<void(long, long)>& progress) {
  check_regular(video);
  VideoIndex ix;
  cv::VideoCapture cap;
  if (!cap.open(video.string(), cv::CAP_FFMPEG) || !cap.isOpened())
    throw InputError(video.string(), 0, "",
                     "cannot open the video (not a video, or a container or codec that OpenCV's FFmpeg "
                     "backend does not read)");
  ix.width = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_WIDTH));
  ix.height = static_cast<int>(cap.get(cv::CAP_PROP_FRAME_HEIGHT));
  ix.container_fps = cap.get(cv::CAP_PROP_FPS);
  if (ix.width < 1 || ix.height < 1 || ix.width > max_image_side || ix.height > max_image_side)
    throw InputError(video.string(), 0, "size",
                     "expected a frame size from 1x1 to " + std::to_string(max_image_side) + "x" +
                         std::to_string(max_image_side) + ", found " + std::to_string(ix.width) + "x" +
                         std::to_string(ix.height));
  const long estimate = std::max(0L, static_cast<long>(cap.get(cv::CAP_PROP_FRAME_COUNT)));
  // grab() decodes without converting to BGR: the times are all this pass needs.
  while (cap.grab()) {
    const double ms = cap.get(cv::CAP_PROP_POS_MSEC);
    const long i = ix.frame_count();
    if (i >= max_frame_count)
      throw InputError(video.string(), 0, "", "more than " + std::to_string(max_frame_count) + " frames");
    if (i > 0 && ms <= 0 && ix.timed_frames == 0 && ix.pts_ms.back() > 0) ix.timed_frames = i;  // the end's drain
    if (ix.timed_frames > 0) {
      const double step = i >= 2 ? ix.pts_ms[ix.timed_frames - 1] - ix.pts_ms[ix.timed_frames - 2] : 40;
      ix.pts_ms.push_back(ix.pts_ms.back() + std::max(step, 1e-3));
      continue;
    }
    if (!std::isfinite(ms) || (i > 0 && ms <= ix.pts_ms.back()))
      throw InputError(video.string(), 0, "frame " + std::to_string(i),
                       "expected increasing frame times, found " + shortest(ms) + " ms after " +
                           (i > 0 ? shortest(ix.pts_ms.back()) : std::string("the start")) +
                           " ms (frames cannot be found by time; remuxing may help: ffmpeg -i IN -c copy OUT.mkv)");
    ix.pts_ms.push_back(ms);
    if (progress && (i + 1) % 256 == 0) progress(i + 1, std::max(estimate, i + 1));
  }
  if (ix.pts_ms.empty()) throw InputError(video.string(), 0, "", "the video holds no frame that can be decoded");
  if (ix.timed_frames == 0) ix.timed_frames = ix.frame_count();
  // The packets, undecoded: which are key frames. Their decode-order positions equal their frames'
  // positions in a closed GOP; where they do not, a seek still lands before the frame and the
  // decoded times say where it is.
  cv::VideoCapture raw(video.string(), cv::CAP_FFMPEG, {cv::CAP_PROP_FORMAT, -1});
  long packet = 0;
  if (raw.isOpened()) {
    while (raw.grab() && packet < ix.frame_count()) {
      if (raw.get(cv::CAP_PROP_LRF_HAS_KEY_FRAME) != 0) ix.keys.push_back(packet);
      ++packet;
    }
  }
  if (ix.keys.empty() || ix.keys.front() != 0) ix.keys.insert(ix.keys.begin(), 0);
  return ix;
}

namespace {

constexpr char kMagic[8] = {'G', 'D', 'V', 'I', 'D', 'X', '1', '\n'};

template <class T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Reads fixed-size values from the bytes, never past their end.
struct Cursor {
  std::string_view b;
  std::size_t at = 0;
  template <class T>
  bool get(T& v) {
    if (sizeof v > b.size() - at) return false;
    std::memcpy(&v, b.data() + at, sizeof v);
    at += sizeof v;
    return true;
  }
  bool take(std::size_t n, std::string_view& out) {
    if (n > b.size() - at) return false;
    out = b.substr(at, n);
    at += n;
    return true;
  }
};

}  // namespace

std::string video_index_bytes(const VideoIndex& ix, const VideoStamp& stamp) {
  std::string s(kMagic, sizeof kMagic);
  put(s, static_cast<std::uint64_t>(stamp.name.size()));
  s += stamp.name;
  put(s, stamp.size);
  put(s, stamp.mtime_ns);
  put(s, static_cast<std::int32_t>(ix.width));
  put(s, static_cast<std::int32_t>(ix.height));
  put(s, ix.container_fps);
  put(s, static_cast<std::uint64_t>(ix.pts_ms.size()));
  put(s, static_cast<std::uint64_t>(ix.keys.size()));
  put(s, static_cast<std::int64_t>(ix.timed_frames));
  for (double t : ix.pts_ms) put(s, t);
  for (long k : ix.keys) put(s, static_cast<std::int64_t>(k));
  put(s, Fnv64().add(s).value());
  return s;
}

std::optional<VideoIndex> parse_video_index(std::string_view bytes, const VideoStamp& stamp) {
  if (bytes.size() < sizeof kMagic + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) return std::nullopt;
  std::uint64_t sum = 0;
  std::memcpy(&sum, bytes.data() + bytes.size() - 8, 8);
  if (Fnv64().add(bytes.substr(0, bytes.size() - 8)).value() != sum) return std::nullopt;
  Cursor c{bytes.substr(0, bytes.size() - 8), sizeof kMagic};
  std::uint64_t name_len = 0, n = 0, nk = 0;
  std::int64_t timed = 0;
  std::string_view name;
  VideoStamp got;
  std::int32_t w = 0, h = 0;
  VideoIndex ix;
  if (!c.get(name_len) || !c.take(name_len, name) || !c.get(got.size) || !c.get(got.mtime_ns) || !c.get(w) ||
      !c.get(h) || !c.get(ix.container_fps) || !c.get(n) || !c.get(nk) || !c.get(timed))
    return std::nullopt;
  got.name = std::string(name);
  if (!(got == stamp)) return std::nullopt;
  const std::size_t left = c.b.size() - c.at;
  if (n == 0 || n > static_cast<std::uint64_t>(max_frame_count) || nk > n || n * 8 + nk * 8 != left)
    return std::nullopt;
  if (timed < 1 || static_cast<std::uint64_t>(timed) > n) return std::nullopt;
  ix.timed_frames = static_cast<long>(timed);
  ix.width = w;
  ix.height = h;
  ix.pts_ms.resize(n);
  ix.keys.resize(nk);
  for (auto& t : ix.pts_ms) c.get(t);
  for (auto& k : ix.keys) {
    std::int64_t v = 0;
    c.get(v);
    k = static_cast<long>(v);
  }
  for (std::size_t i = 0; i < ix.pts_ms.size(); ++i)
    if (!std::isfinite(ix.pts_ms[i]) || (i > 0 && !(ix.pts_ms[i] > ix.pts_ms[i - 1]))) return std::nullopt;
  for (std::size_t i = 0; i < ix.keys.size(); ++i)
    if (ix.keys[i] < 0 || ix.keys[i] >= ix.frame_count() || (i > 0 && ix.keys[i] <= ix.keys[i - 1]))
      return std::nullopt;
  if (ix.keys.empty() || w < 1 || h < 1 || w > max_image_side || h > max_image_side) return std::nullopt;
  return ix;
}

fs::path video_index_cache_path(const fs::path& cache_dir) { return cache_dir / "video-index.bin"; }

std::optional<VideoIndex> read_cached_video_index(const fs::path& video, const fs::path& cache_dir) {
  const fs::path path = video_index_cache_path(cache_dir);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  try {
    // At most 16 bytes per frame and key frame, plus the header.
    return parse_video_index(read_file(path, 16ull * max_frame_count + 4096), video_stamp(video));
  } catch (const InputError&) {
    return std::nullopt;  // unreadable: rebuilt by the caller
  }
}

bool save_video_index(const fs::path& video, const fs::path& cache_dir, const VideoIndex& index) {
  std::error_code ec;
  fs::create_directories(cache_dir, ec);
  if (ec || !is_writable_directory(cache_dir)) return false;
  try {
    atomic_write_file(video_index_cache_path(cache_dir), video_index_bytes(index, video_stamp(video)));
  } catch (const IoError&) {
    return false;  // a full disk: the index still serves this process
  }
  return true;
}

VideoIndex load_or_build_video_index(const fs::path& video, const fs::path& cache_dir,
                                     const std::function<void(long, long)>& progress) {
  check_regular(video);
  if (auto ix = read_cached_video_index(video, cache_dir)) return *ix;
  VideoIndex ix = build_video_index(video, progress);
  save_video_index(video, cache_dir, ix);
  return ix;
}

}  // namespace gd
