// Video drives: random access gives exactly the frame that a decode from the start gives, for
// MJPG, H.264 with B-frames and a variable frame rate; the index is cached and rebuilt when stale or
// damaged; bad videos are refused with the file named.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <thread>

#include "core/drive/drive.hpp"
#include "core/drive/video_frames.hpp"
#include "core/drive/video_index.hpp"
#include "core/util/fs.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// Frames that differ everywhere (a number, a moving disc, a colour ramp): a wrong frame cannot pass
// for the right one.
cv::Mat numbered_frame(int i, int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar((i * 3) % 256, (i * 7) % 256, 60));
  cv::putText(m, std::to_string(i), {8, h / 2}, cv::FONT_HERSHEY_SIMPLEX, 1.2, {255, 255, 255}, 2);
  cv::circle(m, {(i * 5) % w, h - 12}, 8, {0, 0, 255}, -1);
  return m;
}

// Writes n frames with OpenCV; false when this build's FFmpeg cannot write the codec.
bool write_video(const fs::path& path, const char* fourcc, int n, double fps = 25, int w = 160, int h = 96) {
  cv::VideoWriter vw;
  if (!vw.open(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]), fps,
               cv::Size(w, h), true))
    return false;
  for (int i = 0; i < n; ++i) vw.write(numbered_frame(i, w, h));
  vw.release();
  return fs::file_size(path) > 0;
}

// Every frame, decoded from the start: the reference that random access must match exactly.
std::vector<cv::Mat> decode_all(const fs::path& path) {
  cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> out;
  cv::Mat f;
  while (cap.read(f)) out.push_back(f.clone());
  return out;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// Visits every frame in a shuffled order, then jumps far back and forth, then steps forward.
void expect_random_access_exact(VideoFrames& v, const std::vector<cv::Mat>& ref) {
  ASSERT_EQ(v.index().frame_count(), static_cast<long>(ref.size()));
  std::vector<long> order(ref.size());
  std::iota(order.begin(), order.end(), 0L);
  std::shuffle(order.begin(), order.end(), std::mt19937(7));
  const long n = static_cast<long>(ref.size());
  for (long k : {n - 1, 0L, n / 2, n - 2, 1L}) order.push_back(k);
  for (long k = n / 3; k < n / 3 + 20; ++k) order.push_back(k);
  for (long f : order) ASSERT_TRUE(same(v.frame(f), ref[static_cast<std::size_t>(f)])) << "frame " << f;
}

struct VideoDriveTest : ::testing::Test {
  test::TempDir tmp;
};

TEST_F(VideoDriveTest, MjpgFixtureDriveOpensAndEveryFrameMatchesASequentialDecode) {
  fixture::FixtureOptions o;
  o.kind = FrameKind::video;
  o.frames = 60;
  const fs::path dir = fixture::write_fixture_drive(tmp / "V1", o);
  ASSERT_TRUE(fs::exists(dir / "video.avi"));
  Problems p;
  Drive d = Drive::open(dir, p);
  EXPECT_TRUE(d.is_video());
  EXPECT_EQ(d.meta().video, "video.avi");
  EXPECT_EQ(d.frame_count(), 60);
  const auto ref = decode_all(dir / "video.avi");
  ASSERT_EQ(ref.size(), 60u);
  for (long f : {59L, 3L, 30L, 31L, 0L}) EXPECT_TRUE(same(*d.image(f), ref[static_cast<std::size_t>(f)])) << f;
  EXPECT_EQ(d.image(7)->size(), cv::Size(64, 32));
  // Every MJPG frame is a key frame: the index says so and jumps never decode more than the frame.
  EXPECT_EQ(d.video_frames().index().keys.size(), 60u);
  EXPECT_TRUE(fs::exists(video_index_cache_path(dir / ".gazedrop")));
}

TEST_F(VideoDriveTest, H264WithBFramesRandomAccessIsExact) {
  const fs::path path = tmp / "h.mp4";
  if (!write_video(path, "avc1", 300)) GTEST_SKIP() << "this OpenCV's FFmpeg backend cannot write H.264 (avc1)";
  const auto ref = decode_all(path);
  ASSERT_EQ(ref.size(), 300u);
  VideoIndex ix = build_video_index(path);
  EXPECT_LT(ix.keys.size(), 300u / 4) << "H.264 has long GOPs: most frames are not key frames";
  VideoFrames v(path, ix);
  expect_random_access_exact(v, ref);
  // Stepping forward after a jump decodes one frame per step, without seeking.
  v.frame(150);
  const auto before = v.stats();
  for (long f = 151; f < 160; ++f) v.frame(f);
  EXPECT_EQ(v.stats().seeks, before.seeks);
  EXPECT_EQ(v.stats().decoded - before.decoded, 9);
  // A jump hands over the frames it decoded on the way (for stepping back), each the right one.
  std::map<long, cv::Mat> passed;
  VideoFrames one(path, ix, 1);
  one.frame(290, [&](long f, cv::Mat m) { passed[f] = m; });
  EXPECT_FALSE(passed.empty());
  for (const auto& [f, m] : passed) {
    EXPECT_TRUE(f < 290 && f >= 290 - VideoFrames::kPassedKept) << f;
    EXPECT_TRUE(same(m, ref[static_cast<std::size_t>(f)])) << "passed frame " << f;
  }
}

// A video whose frames are not evenly spaced: 3 s of 25 fps, a 2 s pause, 3 s more. The
// container's frame counter (CAP_PROP_POS_FRAMES) is computed from the time at the average rate, so
// after the pause it names the wrong frame; the index's times do not.
TEST_F(VideoDriveTest, VariableFrameRateRandomAccessIsExactWhereTheFrameCounterIsNot) {
  if (std::system("command -v ffmpeg > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "ffmpeg (the Debian package) is needed to make a variable-frame-rate video";
  const fs::path frames = tmp / "png";
  fs::create_directories(frames);
  for (int i = 0; i < 150; ++i)
    cv::imwrite((frames / (std::to_string(100000 + i) + ".png")).string(), numbered_frame(i, 160, 96));
  const fs::path path = tmp / "vfr.mkv";
  const std::string cmd = "ffmpeg -v error -y -framerate 25 -pattern_type glob -i '" + (frames / "*.png").string() +
                          "' -vf \"setpts='(N+if(gte(N,75),50,0))/25/TB'\" -fps_mode vfr -c:v libx264 -g 40 -bf 2 "
                          "-pix_fmt yuv420p '" +
                          path.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto ref = decode_all(path);
  ASSERT_EQ(ref.size(), 150u);
  VideoIndex ix = build_video_index(path);
  ASSERT_EQ(ix.frame_count(), 150);
  EXPECT_NEAR(ix.pts_ms[75] - ix.pts_ms[74], 2040, 1) << "the pause is in the index";
  VideoFrames v(path, ix);
  expect_random_access_exact(v, ref);
  // What the container's counter gives, for the record: other frames for some targets after the
  // pause (a seek that lands on a key frame after it counts from a frame number computed at 25 fps).
  int wrong = 0;
  for (int n = 76; n < 150; n += 3) {
    cv::VideoCapture naive(path.string(), cv::CAP_FFMPEG);
    naive.set(cv::CAP_PROP_POS_FRAMES, n);
    cv::Mat f;
    wrong += !naive.read(f) || !same(f, ref[static_cast<std::size_t>(n)]);
  }
  EXPECT_GT(wrong, 0) << "OpenCV's frame counter happened to be right for every target of a VFR file";
  std::printf("[ vfr ] CAP_PROP_POS_FRAMES gave another frame for %d of 25 targets after the pause\n", wrong);
}

TEST_F(VideoDriveTest, TheIndexIsCachedAndRebuiltWhenTheVideoChangesOrTheCacheIsDamaged) {
  fixture::FixtureOptions o;
  o.kind = FrameKind::video;
  o.frames = 20;
  const fs::path dir = fixture::write_fixture_drive(tmp / "V1", o);
  const fs::path video = dir / "video.avi", cache = video_index_cache_path(dir / ".gazedrop");
  VideoIndex built = load_or_build_video_index(video, dir / ".gazedrop");
  ASSERT_TRUE(fs::exists(cache));
  const std::string bytes = read_file(cache);
  ASSERT_TRUE(parse_video_index(bytes, video_stamp(video)));
  EXPECT_EQ(parse_video_index(bytes, video_stamp(video))->pts_ms, built.pts_ms);
  // Every truncation and every flipped byte is refused (the checksum), never read past the end.
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_FALSE(parse_video_index(bytes.substr(0, n), video_stamp(video)));
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::string b = bytes;
    b[i] = static_cast<char>(b[i] ^ 0x40);
    EXPECT_FALSE(parse_video_index(b, video_stamp(video))) << "byte " << i;
  }
  // Another stamp (the video replaced: size or time) does not match.
  VideoStamp other = video_stamp(video);
  other.mtime_ns += 1;
  EXPECT_FALSE(parse_video_index(bytes, other));
  // A damaged cache is rebuilt on open, and the frames still come out.
  test::write_text(cache, bytes.substr(0, bytes.size() / 2));
  Problems p;
  Drive d = Drive::open(dir, p);
  EXPECT_EQ(d.image(19)->size(), cv::Size(64, 32));
  EXPECT_TRUE(parse_video_index(read_file(cache), video_stamp(video)));
}

TEST_F(VideoDriveTest, BadVideosAreRefusedWithTheFileNamed) {
  fixture::FixtureOptions o;
  o.kind = FrameKind::video;
  o.frames = 20;
  const fs::path dir = fixture::write_fixture_drive(tmp / "V1", o);
  auto refusal = [&]() -> std::string {
    Problems p;
    try {
      Drive::open(dir, p);
    } catch (const InputError& e) {
      return e.problems().str();
    }
    return "";
  };
  const std::string good = test::read_text(dir / "video.avi");
  // Not a video.
  test::write_text(dir / "video.avi", "this is not a video\n");
  EXPECT_NE(refusal().find("video.avi: cannot open the video"), std::string::npos) << refusal();
  // Missing.
  fs::remove(dir / "video.avi");
  EXPECT_NE(refusal().find("video.avi: video not found"), std::string::npos) << refusal();
  // A FIFO: refused at once, never opened (it would block).
  ASSERT_EQ(::mkfifo((dir / "video.avi").c_str(), 0644), 0);
  EXPECT_NE(refusal().find("expected a regular file"), std::string::npos) << refusal();
  fs::remove(dir / "video.avi");
  test::write_text(dir / "video.avi", good);
  // A path out of the drive.
  std::string json = test::read_text(dir / "drive.json");
  std::string outside = json;
  outside.replace(outside.find("\"video.avi\""), 11, "\"../x.avi\"");
  test::write_text(dir / "drive.json", outside);
  EXPECT_NE(refusal().find("drive.json:"), std::string::npos);
  EXPECT_NE(refusal().find("video: expected the video's file name, relative to the drive folder and inside it"),
            std::string::npos)
      << refusal();
  // Another size than drive.json says.
  std::string wide = json;
  wide.replace(wide.find("\"width\": 64"), 11, "\"width\": 66");
  test::write_text(dir / "drive.json", wide);
  EXPECT_NE(refusal().find("size: expected 66x32 (drive.json width x height), found 64x32"), std::string::npos)
      << refusal();
  test::write_text(dir / "drive.json", json);
  EXPECT_EQ(refusal(), "");
}

TEST_F(VideoDriveTest, AVideoShorterThanTheTableMarksTheMissingFramesBad) {
  fixture::FixtureOptions o;
  o.kind = FrameKind::video;
  o.frames = 20;
  const fs::path dir = fixture::write_fixture_drive(tmp / "V1", o);
  ASSERT_TRUE(write_video(dir / "video.avi", "MJPG", 15, 10, 64, 32));
  Problems warm;
  load_or_build_video_index(dir / "video.avi", dir / ".gazedrop");  // indexed, as import does
  // Refused by the headless commands ...
  try {
    Drive::open(dir, warm);
    ADD_FAILURE() << "a video with 15 of 20 frames was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.problems().str().find("expected 20 frames (drive.json frame_count), found 15 in the video"),
              std::string::npos)
        << e.problems().str();
  }
  // ... kept by the review TUI, with frames 15..19 marked.
  Problems p;
  Drive d = Drive::open(dir, p, BadFrames::keep);
  EXPECT_EQ(d.bad_frames().size(), 5u);
  ASSERT_NE(d.bad_frame(17), nullptr);
  EXPECT_EQ(d.bad_frame(17)->message, "beyond the video's end");
  EXPECT_EQ(d.image(14)->size(), cv::Size(64, 32));
  EXPECT_THROW(d.image(17), InputError);
}

// A video replaced after it was indexed (here: shorter, other content) gives an error naming the
// file and the frame, never a wrong frame or a crash.
TEST_F(VideoDriveTest, AVideoChangedAfterIndexingIsAnErrorNotAWrongFrame) {
  const fs::path path = tmp / "v.avi";
  ASSERT_TRUE(write_video(path, "MJPG", 30));
  VideoFrames v(path, build_video_index(path));
  ASSERT_TRUE(write_video(path, "MJPG", 20, 12.5));  // other times, fewer frames
  for (long f : {25L, 10L, 29L}) {
    try {
      const cv::Mat m = v.frame(f);
      ADD_FAILURE() << "frame " << f << " of a changed video was given out";
    } catch (const InputError& e) {
      EXPECT_NE(e.problems().str().find("v.avi"), std::string::npos) << e.problems().str();
      EXPECT_NE(e.problems().str().find("frame " + std::to_string(f)), std::string::npos) << e.problems().str();
    }
  }
}

TEST_F(VideoDriveTest, ThreadsReadingDifferentPlacesAllGetTheirFrames) {
  const fs::path path = tmp / "h.avi";
  ASSERT_TRUE(write_video(path, "MJPG", 120));
  const auto ref = decode_all(path);
  VideoFrames v(path, build_video_index(path));
  std::vector<std::thread> threads;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 3; ++t)
    threads.emplace_back([&, t] {
      for (long k = 0; k < 120; ++k) {
        const long f = t == 0 ? k : (k * 37 + t * 11) % 120;
        if (!same(v.frame(f), ref[static_cast<std::size_t>(f)])) ++wrong;
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace
