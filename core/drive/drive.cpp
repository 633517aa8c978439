#include "core/drive/drive.hpp"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/drive/frame_cache.hpp"
#include "core/drive/image_header.hpp"
#include "core/drive/video_frames.hpp"
#include "core/util/format.hpp"

namespace gd {

const char* to_string(FrameKind k) {
  switch (k) {
    case FrameKind::png:
      return "png";
    case FrameKind::jpg:
      return "jpg";
    case FrameKind::video:
      return "video";
    case FrameKind::none:
      return "none";
  }
  return "?";
}

std::string steering_origin(const DriveMeta& m) {
  if (!m.extra.is_object() || !m.extra.contains("import") || !m.extra["import"].is_object()) return "";
  const auto& im = m.extra["import"];
  const std::string from = im.contains("from") && im["from"].is_string() ? im["from"].get<std::string>() : "";
  auto num = [&](const char* k) {
    return im.contains(k) && im[k].is_number() ? std::optional<double>(im[k].get<double>()) : std::nullopt;
  };
  if (from == "udacity" && num("steering_scale_deg")) return "Udacity s x " + shortest(*num("steering_scale_deg"));
  if (from == "datad" && num("steering_scale_deg")) return "CARLA steer x " + shortest(*num("steering_scale_deg"));
  if (from == "dreyeve") return "derived from the course";
  if (from == "video" && im.contains("steering_unit") && im["steering_unit"].is_string()) {
    const std::string u = im["steering_unit"].get<std::string>();
    if (u == "rad") return "rad x 57.2958";
    if (u.rfind("norm:", 0) == 0) return "[-1,1] x " + u.substr(5);
  }
  return "";
}

std::string frame_file_stem(long frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06ld", frame);
  return buf;
}

std::string folder_name_of(const std::filesystem::path& dir) {
  auto p = dir.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return p.filename().string();
}

std::string Drive::folder_name() const { return folder_name_of(dir_); }

double Drive::duration() const {
  if (rows_.empty()) return 0;
  double dt = meta_.fps > 0 ? 1.0 / meta_.fps : 0;
  return rows_.back().t - rows_.front().t + dt;
}

bool Drive::has_recorded_gaze_map(long frame) const {
  return frame >= 0 && frame < static_cast<long>(gaze_map_frames_.size()) &&
         gaze_map_frames_[static_cast<std::size_t>(frame)];
}

std::size_t Drive::recorded_gaze_map_count() const {
  return static_cast<std::size_t>(std::count(gaze_map_frames_.begin(), gaze_map_frames_.end(), true));
}

std::filesystem::path Drive::frame_path(long frame) const {
  if (is_video()) return dir_ / meta_.video;
  return dir_ / "frames" / (frame_file_stem(frame) + "." + to_string(meta_.frames));
}

std::filesystem::path Drive::gaze_map_path(long frame) const {
  return dir_ / "gaze_maps" / (frame_file_stem(frame) + ".png");
}

static cv::Mat decode_frame(const std::filesystem::path& path, int width, int height) {
  // The header's size before decoding: a small file can claim a huge image, and decoding it would
  // take seconds and gigabytes before the size check below.
  if (auto h = read_image_header(path); h && (h->width != width || h->height != height))
    throw InputError(path.string(), 0, "size",
                     "expected " + std::to_string(width) + "x" + std::to_string(height) +
                         " (drive.json width x height), found " + std::to_string(h->width) + "x" +
                         std::to_string(h->height) + " in its header");
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) throw InputError(path.string(), 0, "", "cannot decode the image (missing, truncated or not an image)");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  if (m.depth() != CV_8U)
    throw InputError(path.string(), 0, "", "expected an 8- or 16-bit image, found another pixel depth");
  if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  if (m.channels() == 2) cv::extractChannel(m, m, 0);  // gray + alpha
  if (m.cols != width || m.rows != height)
    throw InputError(path.string(), 0, "size",
                     "expected " + std::to_string(width) + "x" + std::to_string(height) +
                         " (drive.json width x height), found " + std::to_string(m.cols) + "x" +
                         std::to_string(m.rows));
  return m;
}

std::shared_ptr<const cv::Mat> Drive::image(long frame) const {
  if (!has_images()) throw InputError((dir_ / "drive.json").string(), 0, "frames", "this drive has no images");
  if (frame < 0 || frame >= frame_count())
    throw InputError(dir_.string(), 0, "frame",
                     "expected 0.." + std::to_string(frame_count() - 1) + ", found " + std::to_string(frame));
  if (is_video())
    return cache_->get(frame, [this](long f) {
      return video_frames().frame(f, [this](long passed, cv::Mat m) { cache_->put(passed, std::move(m)); });
    });
  return cache_->get(frame, [this](long f) { return decode_frame(frame_path(f), meta_.width, meta_.height); });
}

const VideoIndex* Drive::video_index_if_known() const {
  return video_ && video_->opened() ? &video_->frames().index() : nullptr;
}

VideoFrames& Drive::video_frames() const {
  if (!video_) throw InputError((dir_ / "drive.json").string(), 0, "frames", "this drive has no video");
  VideoFrames& v = video_->frames();
  if (v.index().width != meta_.width || v.index().height != meta_.height)
    throw InputError(v.path().string(), 0, "size",
                     "expected " + std::to_string(meta_.width) + "x" + std::to_string(meta_.height) +
                         " (drive.json width x height), found " + std::to_string(v.index().width) + "x" +
                         std::to_string(v.index().height));
  return v;
}

const Problem* Drive::bad_frame(long frame) const {
  auto it = bad_.find(frame);
  return it == bad_.end() ? nullptr : &it->second;
}

long Drive::frame_at_time(double time) const {
  auto it = std::upper_bound(rows_.begin(), rows_.end(), time, [](double t, const FrameRow& r) { return t < r.t; });
  if (it == rows_.begin()) return 0;
  return static_cast<long>(it - rows_.begin()) - 1;
}

}  // namespace gd
