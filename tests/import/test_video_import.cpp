// import video: a video and a table of signals become a video drive; the signals are matched,
// interpolated or marked not covered (exclude) as the report says, in the units asked for.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/drive_lock.hpp"
#include "core/drive/video_frames.hpp"
#include "core/import/video_import.hpp"
#include "core/labels/label_store.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// 50 frames at 10 fps (MJPG: every build writes it).
fs::path write_video(const fs::path& path, int n = 50) {
  cv::VideoWriter vw(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
  for (int i = 0; i < n; ++i) {
    cv::Mat m(48, 64, CV_8UC3, cv::Scalar(i * 5, 100, 200 - i * 3));
    cv::putText(m, std::to_string(i), {4, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.8, {255, 255, 255}, 2);
    vw.write(m);
  }
  return path;
}

struct VideoImportTest : ::testing::Test {
  test::TempDir tmp;
  fs::path video = write_video(tmp / "cam.avi");
};

// Steering 2t deg at 25 Hz from t = 0.52 s to 4.0 s, a 1 s hole at 2.0-3.0 s; the table's clock is
// 0.3 s behind the video's (--offset 0.3).
TEST_F(VideoImportTest, TimestampedSignalsAreMatchedInterpolatedOrExcluded) {
  std::string csv = "time,steer_rad,v_kmh,ot\n";
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.04 * k;
    if (t < 0.52 - 1e-9 || (t > 2.0 + 1e-9 && t < 3.0 - 1e-9)) continue;
    csv += std::to_string(t) + "," + std::to_string(2 * t * std::numbers::pi / 180) + "," + std::to_string(36.0) + "," +
           (t >= 1.0 && t < 1.5 ? "1" : "0") + "\n";
  }
  test::write_text(tmp / "sig.csv", csv);
  VideoImportOptions o;
  o.video = video;
  o.out = tmp / "D";
  o.signals = tmp / "sig.csv";
  o.steering_column = "steer_rad";
  o.steering_unit = "rad";
  o.time_column = "time";
  o.speed_column = "v_kmh";
  o.speed_unit = "km/h";
  o.overtake_column = "ot";
  o.offset_s = 0.3;
  const VideoImportResult r = import_video(o);
  Problems p;
  Drive d = Drive::open(o.out, p);
  ASSERT_EQ(d.frame_count(), 50);
  EXPECT_TRUE(d.is_video());
  // Frame i is at 0.1 i s of the video, 0.1 i - 0.3 s of the table.
  for (long i = 0; i < 50; ++i) {
    const double tau = 0.1 * static_cast<double>(i) - 0.3;
    const FrameRow& row = d.frames()[static_cast<std::size_t>(i)];
    EXPECT_NEAR(row.t, 0.1 * static_cast<double>(i), 1e-9);
    const bool covered = tau >= 0.52 - 1e-6 && tau <= 4.0 + 1e-6 && !(tau > 2.0 + 1e-6 && tau < 3.0 - 1e-6);
    if (covered) {
      EXPECT_NEAR(row.steering, 2 * tau, 1e-4) << "frame " << i;
      EXPECT_NEAR(row.speed, 10.0, 1e-9);
      const double row_before = std::floor(tau / 0.04 + 1e-6) * 0.04;  // the button is the last row's at or before
      EXPECT_EQ(row.overtake_button, row_before >= 1.0 - 1e-6 && row_before < 1.5 - 1e-6) << "frame " << i;
    }
  }
  // Not covered: frames 0-8 (before 0.52 s on the table's clock) and 24-32 (the hole, 2.1-2.9 s);
  // frames 43..49 are past the table's end (4.0 s = frame 43).
  ASSERT_TRUE(r.report.resampled);
  const std::vector<std::pair<long, long>> want = {{0, 9}, {24, 33}, {44, 50}};
  EXPECT_EQ(r.uncovered, want);
  EXPECT_EQ(r.report.resampled->held, 9 + 9 + 6);
  EXPECT_EQ(r.report.resampled->matched + r.report.resampled->interpolated + r.report.resampled->held, 50);
  EXPECT_GT(r.report.resampled->matched, 0);
  EXPECT_GT(r.report.resampled->interpolated, 0);
  // They are exclude segments in labels.json, so training skips them.
  LabelStore labels = LabelStore::open_read_only(d, p);
  long excluded = 0;
  for (const Segment& s : labels.segments())
    if (s.kind == SegmentKind::exclude) excluded += s.length();
  EXPECT_EQ(excluded, 24);
  // The frames are the video's.
  cv::VideoCapture cap(video.string(), cv::CAP_FFMPEG);
  cv::Mat f;
  for (int i = 0; i <= 37; ++i) cap.read(f);
  EXPECT_EQ(cv::norm(*d.image(37), f, cv::NORM_INF), 0);
  // The index was written at import, for the drive's own copy of the video.
  EXPECT_TRUE(d.video_index_if_known());
  // The drive says how its degrees came from the table (overlays, timelines and eval print it).
  EXPECT_EQ(steering_origin(d.meta()), "rad x 57.2958");
}

TEST_F(VideoImportTest, PerFrameTableAndNormalisedSteering) {
  std::string csv = "steering,speed\n";
  for (int i = 0; i < 53; ++i) csv += std::to_string(i % 2 ? -0.5 : 0.25) + ",20\n";
  test::write_text(tmp / "sig.csv", csv);
  VideoImportOptions o;
  o.video = video;
  o.out = tmp / "D";
  o.signals = tmp / "sig.csv";
  o.steering_unit = "norm:25";
  const VideoImportResult r = import_video(o);
  Problems p;
  Drive d = Drive::open(o.out, p);
  EXPECT_DOUBLE_EQ(d.frames()[0].steering, 6.25);
  EXPECT_EQ(steering_origin(d.meta()), "[-1,1] x 25");
  EXPECT_DOUBLE_EQ(d.frames()[49].steering, -12.5);
  EXPECT_DOUBLE_EQ(d.frames()[3].speed, 20);
  EXPECT_EQ(r.report.resampled->matched, 50);
  EXPECT_EQ(r.report.resampled->rows_unused, 3);
  EXPECT_TRUE(r.uncovered.empty());
}

TEST_F(VideoImportTest, RefusalsNameTheFileAndWriteNothing) {
  VideoImportOptions o;
  o.video = video;
  o.out = tmp / "D";
  o.signals = tmp / "sig.csv";
  test::write_text(tmp / "sig.csv", "t,angle\n0,1\n");
  o.time_column = "t";
  try {
    import_video(o);
    ADD_FAILURE() << "a table without the steering column was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.problems().str().find("sig.csv:1"), std::string::npos) << e.problems().str();
    EXPECT_NE(e.problems().str().find("missing: steering"), std::string::npos) << e.problems().str();
  }
  EXPECT_FALSE(fs::exists(o.out));
  test::write_text(tmp / "sig.csv", "t,steering\n0,1\n0.2,nan\n0.1,2\n");
  try {
    import_video(o);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(e.problems().str().find("sig.csv:3: steering: expected a finite steering angle, found 'nan'"),
              std::string::npos)
        << e.problems().str();
  }
  o.signals.reset();
  o.steering_unit = "grad";
  EXPECT_THROW(import_video(o), InputError);
  o.steering_unit = "deg";
  test::write_text(tmp / "fake.mp4", "not a video");
  o.video = tmp / "fake.mp4";
  EXPECT_THROW(import_video(o), InputError);
  EXPECT_FALSE(fs::exists(o.out));
}

TEST_F(VideoImportTest, CommandLineReportAndJson) {
  test::write_text(tmp / "sig.csv", "t,steering\n0,1\n2.5,3.5\n");
  auto r = test::gazedrop("import video " + test::q(video) + " --out " + test::q(tmp / "D") + " --steering " +
                          test::q(tmp / "sig.csv") + " --time-column t --json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["importer"], "video");
  EXPECT_EQ(j["written"], 50);
  EXPECT_EQ(j["resampled"]["matched"], 2);        // frames 0 and 25
  EXPECT_EQ(j["resampled"]["interpolated"], 24);  // 1..24
  EXPECT_EQ(j["resampled"]["not_covered"], 24);   // 26..49
  auto info = test::gazedrop("info " + test::q(tmp / "D"));
  EXPECT_TRUE(test::contains(info.out, "video      video.avi, 50 frames indexed, 50 key frames")) << info.out;
  EXPECT_TRUE(test::contains(info.out, "1 exclude (24 frames)")) << info.out;
  auto again = test::gazedrop("import video " + test::q(video) + " --out " + test::q(tmp / "D"));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_TRUE(test::contains(again.err, "not empty")) << again.err;
}

// --force replaces a drive's video and signals, but never its labels, nor a drive open in the TUI.
TEST_F(VideoImportTest, ForceNeverDeletesLabelsNorADriveBeingEdited) {
  test::write_text(tmp / "sig.csv", "t,steering\n0,1\n2.5,3.5\n");
  const std::string cmd = "import video " + test::q(video) + " --out " + test::q(tmp / "D") + " --steering " +
                          test::q(tmp / "sig.csv") + " --time-column t --quiet --force";
  ASSERT_EQ(test::gazedrop(cmd).exit_code, 0);
  const std::string labels = test::read_text(tmp / "D" / "labels.json");  // the uncovered frames' exclude
  auto r = test::gazedrop(cmd);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(test::contains(r.err, "labels.json: the folder holds a drive with labels, which --force would delete"))
      << r.err;
  EXPECT_EQ(test::read_text(tmp / "D" / "labels.json"), labels);
  EXPECT_TRUE(fs::exists(tmp / "D" / "video.avi"));
  for (const char* f : {"labels.json", "labels.journal"}) fs::rename(tmp / "D" / f, tmp / f);
  {
    DriveLock editor = DriveLock::acquire(tmp / "D");
    auto locked = test::gazedrop(cmd);
    EXPECT_EQ(locked.exit_code, 1);
    EXPECT_TRUE(test::contains(locked.err, "being edited by another gazedrop")) << locked.err;
    EXPECT_TRUE(fs::exists(tmp / "D" / "video.avi"));
  }
  auto replaced = test::gazedrop(cmd);  // moved away and closed: replaced
  EXPECT_EQ(replaced.exit_code, 0) << replaced.err;
}

}  // namespace
