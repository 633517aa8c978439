#include "core/drive/drive_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/drive/drive_lock.hpp"
#include "core/util/format.hpp"
#include "core/util/fs.hpp"

namespace gd {

namespace fs = std::filesystem;

namespace {

// Creates or truncates `path` with `content`, without fsync (the drive folder is made whole by its
// last file, drive.json). Throws IoError naming the file and errno ("No space left on device").
void write_whole_file(const fs::path& path, std::string_view content) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(errno_message("cannot create the file", path));
  while (!content.empty()) {
    ssize_t w = ::write(fd, content.data(), content.size());
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      std::string msg = errno_message("write failed", path);
      ::close(fd);
      throw IoError(msg);
    }
    content.remove_prefix(static_cast<std::size_t>(w));
  }
  if (::close(fd) != 0) throw IoError(errno_message("close failed", path));
}

// A recording's file into the drive: hard-linked (the same inode, no space), else copied.
void link_or_copy(const fs::path& source, const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  ec.clear();
  fs::create_hard_link(source, path, ec);
  if (!ec) return;
  // A copy goes to a hidden name first: a full disk leaves no partial video under the drive's name.
  const fs::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  ec.clear();
  fs::copy_file(source, tmp, fs::copy_options::overwrite_existing, ec);
  if (!ec) fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw IoError(path.string() + ": cannot copy " + source.string() + ": " + ec.message());
  }
}

}  // namespace

DriveWriter::DriveWriter(fs::path dir, DriveMeta meta, bool force) : dir_(std::move(dir)), meta_(std::move(meta)) {
  std::error_code ec;
  if (fs::exists(dir_, ec)) {
    if (!fs::is_directory(dir_, ec))
      throw InputError(dir_.string(), 0, "", "expected a folder for the new drive, found a file");
    if (!fs::is_empty(dir_, ec)) {
      if (!force)
        throw InputError(dir_.string(), 0, "", "the folder is not empty (use --force to replace the drive in it)");
      // Labels are the user's work: --force replaces a drive's recorded files, never its labels. A
      // labels file that is not a plain file (a FIFO, a link) counts as labels too.
      for (const char* labels : {"labels.json", "labels.journal"}) {
        const fs::path p = dir_ / labels;
        const auto st = fs::symlink_status(p, ec);
        if (!fs::exists(st)) continue;
        if (!fs::is_regular_file(st) || fs::file_size(p, ec) > 0)
          throw InputError(p.string(), 0, "",
                           "the folder holds a drive with labels, which --force would delete; move them away or "
                           "choose another folder");
      }
      // Probed, not held: the importers open the drive's labels as editors themselves.
      if (fs::exists(fs::symlink_status(dir_ / ".lock", ec))) DriveLock::acquire(dir_);
      for (const char* name : {"drive.json", "frames.csv", "gaze.csv", "labels.json", "labels.journal", "video.avi"})
        fs::remove(dir_ / name, ec);
      fs::remove_all(dir_ / "frames", ec);
      fs::remove_all(dir_ / "gaze_maps", ec);
      fs::remove_all(dir_ / ".gazedrop", ec);
    }
  }
  created_ = !fs::exists(dir_, ec);
  fs::create_directories(dir_, ec);
  if (ec) throw IoError(dir_.string() + ": cannot create the folder: " + ec.message());
  if (meta_.frames != FrameKind::none && meta_.frames != FrameKind::video) {
    fs::create_directories(dir_ / "frames", ec);
    if (ec) throw IoError((dir_ / "frames").string() + ": cannot create the folder: " + ec.message());
  }
}

void DriveWriter::add_frame(const FrameRow& row, const cv::Mat& image) {
  if (meta_.frames == FrameKind::none) return add_frame_row(row);
  if (image.cols != meta_.width || image.rows != meta_.height)
    throw std::invalid_argument("DriveWriter::add_frame: image size differs from the drive's width x height");
  if (meta_.frames == FrameKind::video) return add_video_frame(row, image);
  fs::path path = dir_ / "frames" / (frame_file_stem(static_cast<long>(rows_.size())) + "." + to_string(meta_.frames));
  std::vector<int> params;
  if (meta_.frames == FrameKind::png) {
    params = {cv::IMWRITE_PNG_COMPRESSION, png_compression_};
    if (png_strategy_ >= 0) params.insert(params.end(), {cv::IMWRITE_PNG_STRATEGY, png_strategy_});
  } else
    params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality_};
  // Encoded in memory, written by us: a failed write (a full disk) is an IoError naming the file and
  // errno, never libpng's own "Write Error" on stderr.
  std::vector<uchar> bytes;
  if (!cv::imencode(std::string(".") + to_string(meta_.frames), image, bytes, params))
    throw IoError(path.string() + ": cannot encode the image");
  write_whole_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  rows_.push_back(row);
}

void DriveWriter::add_frame_file(const FrameRow& row, const fs::path& source) {
  link_or_copy(source,
               dir_ / "frames" / (frame_file_stem(static_cast<long>(rows_.size())) + "." + to_string(meta_.frames)));
  rows_.push_back(row);
}

void DriveWriter::add_frame_row(const FrameRow& row) { rows_.push_back(row); }

// Frames given one by one become an MJPG AVI: every frame a key frame, readable by every FFmpeg
// build (for H.264 and the rest, `gazedrop import video` takes the file as it is).
void DriveWriter::add_video_frame(const FrameRow& row, const cv::Mat& image) {
  if (!video_writer_) {
    if (meta_.video.empty()) meta_.video = "video.avi";
    const fs::path path = dir_ / meta_.video;
    video_writer_ = std::make_unique<cv::VideoWriter>();
    if (!video_writer_->open(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                             meta_.fps > 0 ? meta_.fps : 10, cv::Size(meta_.width, meta_.height), true))
      throw IoError(path.string() + ": cannot create the video (OpenCV's FFmpeg backend refused MJPG/AVI)");
  }
  cv::Mat bgr = image;
  if (image.channels() == 1) cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  video_writer_->write(bgr);
  rows_.push_back(row);
}

void DriveWriter::set_video_file(const fs::path& source, const std::string& name) {
  link_or_copy(source, dir_ / name);
  meta_.video = name;
}

void DriveWriter::set_gaze(std::vector<GazeSample> samples) {
  gaze_ = std::move(samples);
  has_gaze_ = true;
}

std::string frames_csv_text(const std::vector<FrameRow>& rows, bool recovery_column) {
  std::string s = recovery_column ? "frame,t,steering,speed,overtake_button,recovery\n"
                                  : "frame,t,steering,speed,overtake_button\n";
  s.reserve(s.size() + rows.size() * 40);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const FrameRow& r = rows[i];
    s += std::to_string(i) + "," + shortest(r.t) + "," + shortest(r.steering) + "," + shortest(r.speed) + "," +
         (r.overtake_button ? "1" : "0");
    if (recovery_column) s += r.recovery ? ",1" : ",0";
    s += "\n";
  }
  return s;
}

std::string gaze_csv_text(const std::vector<GazeSample>& samples) {
  std::string s = "t,x,y,valid\n";
  s.reserve(s.size() + samples.size() * 32);
  for (const GazeSample& g : samples) {
    s += shortest(g.t) + ",";
    if (g.valid && std::isfinite(g.x) && std::isfinite(g.y))
      s += shortest(g.x) + "," + shortest(g.y) + ",1\n";
    else
      s += ",,0\n";
  }
  return s;
}

nlohmann::ordered_json drive_json(const DriveMeta& m) {
  nlohmann::ordered_json j;
  j["format"] = "gazedrop-drive/1";
  j["name"] = m.name;
  j["track"] = m.track;
  j["fps"] = m.fps;
  j["frame_count"] = m.frame_count;
  j["width"] = m.width;
  j["height"] = m.height;
  j["frames"] = to_string(m.frames);
  if (m.frames == FrameKind::video) j["video"] = m.video;
  j["steering_unit"] = "deg";
  j["source"] = m.source;
  if (m.gaze) j["gaze"] = {{"rate_hz", m.gaze->rate_hz}, {"device", m.gaze->device}, {"pairing", m.gaze->pairing}};
  if (m.extra.is_object())
    for (auto it = m.extra.begin(); it != m.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

void write_drive_json(const fs::path& dir, const DriveMeta& meta) {
  atomic_write_file(dir / "drive.json", drive_json(meta).dump(2) + "\n");
}

void write_gaze_csv(const fs::path& dir, const std::vector<GazeSample>& samples) {
  atomic_write_file(dir / "gaze.csv", gaze_csv_text(samples));
}

DriveWriter::~DriveWriter() {
  if (!created_ || finished_) return;
  // Stopped before finish() (a full disk, an error, a signal): a folder this writer made goes whole.
  video_writer_.reset();
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void DriveWriter::finish() {
  if (video_writer_) video_writer_->release();
  meta_.frame_count = static_cast<long>(rows_.size());
  atomic_write_file(dir_ / "frames.csv", frames_csv_text(rows_, recovery_column_));
  if (has_gaze_) write_gaze_csv(dir_, gaze_);
  write_drive_json(dir_, meta_);
  finished_ = true;
}

}  // namespace gd
