#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <opencv2/imgcodecs.hpp>

#include "core/drive/drive.hpp"
#include "core/gaze/gaze_map.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/time_scale.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;

namespace {

cv::Point argmax(const cv::Mat& m) {
  cv::Point p;
  cv::minMaxLoc(m, nullptr, nullptr, nullptr, &p);
  return p;
}

// Gaze maps are computed on the TUI's worker thread while other threads may fork (a library, a
// child process): with OpenBLAS as the system BLAS, a fork tears its thread pool down under a call
// in flight, so the maps must never enter the system BLAS. The alarm ends a hung run.
TEST(GazeMap, SurvivesForksInAnotherThread) {
  ::alarm(static_cast<unsigned>(test::budget(60)));
  std::vector<GazePoint> points;
  for (int i = 0; i < 30; ++i) points.push_back({0.3f + 0.01f * static_cast<float>(i), 0.5f, i / 60.0});
  std::atomic<bool> stop{false};
  std::atomic<long> maps{0};
  auto worker = std::async(std::launch::async, [&] {
    while (!stop) {
      cv::Mat m = gaze_map_from_points(points, 320, 160, 0.05);
      if (!m.empty()) ++maps;
    }
  });
  for (int i = 0; i < 30; ++i) {
    pid_t pid = ::fork();
    if (pid == 0) ::_exit(0);
    ::waitpid(pid, nullptr, 0);
    ::usleep(5000);
  }
  stop = true;
  if (worker.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    ADD_FAILURE() << "gaze_map_from_points hung after a fork in another thread (" << maps << " maps)";
    std::fflush(nullptr);
    ::_exit(1);  // the thread cannot be joined
  }
  ::alarm(0);
  EXPECT_GT(maps.load(), 0);
}

TEST(GazeMap, HasUnitMassAndPeaksAtThePoint) {
  cv::Mat m = gaze_map_from_points({{0.25f, 0.75f, 0.0}}, 200, 100, 0.05);
  ASSERT_EQ(m.type(), CV_32F);
  EXPECT_NEAR(cv::sum(m)[0], 1.0, 1e-5);
  cv::Point p = argmax(m);
  EXPECT_NEAR(p.x, 49.5, 0.6);  // pixel centres at c + 0.5
  EXPECT_NEAR(p.y, 74.5, 0.6);
}

TEST(GazeMap, SigmaIsAFractionOfTheWidth) {
  // The horizontal spread of one splat is sigma = 0.05 * 400 = 20 px.
  cv::Mat m = gaze_map_from_points({{0.5f, 0.5f, 0.0}}, 400, 400, 0.05);
  double mean = 0, var = 0;
  for (int c = 0; c < m.cols; ++c) mean += (c + 0.5) * cv::sum(m.col(c))[0];
  for (int c = 0; c < m.cols; ++c) var += (c + 0.5 - mean) * (c + 0.5 - mean) * cv::sum(m.col(c))[0];
  EXPECT_NEAR(mean, 200.0, 1e-3);
  EXPECT_NEAR(std::sqrt(var), 20.0, 0.05);
}

TEST(GazeMap, WindowTakesValidSamplesBeforeTheFrameOnly) {
  std::vector<GazeSample> s = {{0.0, 0.1f, 0.1f, true},  // too early for t = 1.0 with 0.5 s
                               {0.6, 0.2f, 0.2f, true},
                               {0.8, NAN, NAN, false},    // invalid
                               {1.0, 0.3f, 0.3f, true},   // at the frame time: included
                               {1.1, 0.9f, 0.9f, true}};  // after the frame
  auto pts = gaze_points_in_window(s, 1.0, 0.5);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_FLOAT_EQ(pts[0].x, 0.2f);
  EXPECT_FLOAT_EQ(pts[1].x, 0.3f);
  EXPECT_TRUE(gaze_points_in_window(s, 3.0, 0.5).empty());
  EXPECT_TRUE(gaze_map_from_points({}, 10, 10, 0.05).empty());
}

TEST(GazeMap, TwoPointsGiveTwoEqualPeaks) {
  cv::Mat m = gaze_map_from_points({{0.2f, 0.5f, 0.0}, {0.8f, 0.5f, 0.0}}, 100, 50, 0.03);
  EXPECT_NEAR(m.at<float>(25, 20), m.at<float>(25, 80), 1e-7);
  EXPECT_GT(m.at<float>(25, 20), 10 * m.at<float>(25, 50));
}

TEST(GazeMap, CenterBlobIsCentredWithUnitMass) {
  cv::Mat b = center_blob(64, 32);
  EXPECT_NEAR(cv::sum(b)[0], 1.0, 1e-5);
  cv::Point p = argmax(b);
  EXPECT_NEAR(p.x, 31.5, 0.6);
  EXPECT_NEAR(p.y, 15.5, 0.6);
}

TEST(GazeMap, RealGazeOfADriveAndRecordedMapsWin) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  Problems p;
  {
    Drive d = Drive::open(tmp / "d", p);
    RealGaze g = real_gaze_map(d, 5, 64, 32);
    ASSERT_FALSE(g.map.empty());
    EXPECT_FALSE(g.recorded);
    EXPECT_GE(g.points, 25);  // 0.5 s at 60 Hz, minus the odd blink
    EXPECT_LE(g.points, 31);
  }
  std::filesystem::create_directories(tmp / "d" / "gaze_maps");
  cv::Mat rec(32, 64, CV_16UC1, cv::Scalar(0));
  rec.at<uint16_t>(4, 60) = 65535;
  cv::imwrite((tmp / "d" / "gaze_maps" / "000005.png").string(), rec);
  Drive d = Drive::open(tmp / "d", p);
  RealGaze g = real_gaze_map(d, 5, 64, 32);
  EXPECT_TRUE(g.recorded);
  EXPECT_EQ(argmax(g.map), cv::Point(60, 4));
  EXPECT_NEAR(cv::sum(g.map)[0], 1.0, 1e-5);
  EXPECT_FALSE(real_gaze_map(d, 6, 64, 32).recorded);
}

// A few bytes can claim a huge image, or be another format that OpenCV decodes: refused from the
// header, before the decoder allocates anything (both inputs hung the gaze_maps fuzz harness).
TEST(GazeMap, RecordedMapsAreRefusedFromTheirHeaderWhenHugeOrNotPng) {
  const std::string corpus = std::string(GAZEDROP_SOURCE_DIR) + "/tests/fuzz/corpus/gaze_maps/";
  auto message = [](const std::string& path) {
    try {
      load_gaze_map_png(path, 64, 32);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string m = message(corpus + "hang-png-claims-20000x20000");
  EXPECT_NE(m.find("size: expected a gaze map of at most 4096x4096, found 20000x20000"), std::string::npos) << m;
  m = message(corpus + "hang-pgm-claims-30000x30000");
  EXPECT_NE(m.find("expected a PNG gaze map, found a file that is neither a JPEG nor a PNG"), std::string::npos) << m;
}

}  // namespace

// 200,000 samples at one timestamp made `export` run past 30 s: the direct sum costs samples x
// width x height (and 380 MB of Gaussian factors). Above gaze_map_direct_limit samples the map is
// splatted and convolved: fast, and the same map up to a fraction of a pixel.
TEST(GazeMap, ManySamplesInOneWindowAreFastAndMatchTheDirectSum) {
  std::vector<GazeSample> samples;
  for (int i = 0; i < 200000; ++i) samples.push_back({5.0, 0.3f + 0.4f * static_cast<float>(i % 2), 0.5f, true});
  samples.push_back({5.5, 0.9f, 0.9f, true});
  const auto t0 = std::chrono::steady_clock::now();
  const auto points = gaze_points_in_window(samples, 5.2, 0.5);
  ASSERT_EQ(points.size(), 200000u);
  cv::Mat many = gaze_map_from_points(points, 320, 160, 0.05);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(s, test::budget(0.5)) << "a window of 200,000 samples took " << s << " s";
  cv::Mat two = gaze_map_from_points({{0.3f, 0.5f, 5.0}, {0.7f, 0.5f, 5.0}}, 320, 160, 0.05);
  ASSERT_FALSE(many.empty());
  EXPECT_NEAR(cv::sum(many)[0], 1.0, 1e-4);
  double peak = 0, diff = 0;
  cv::minMaxLoc(two, nullptr, &peak);
  cv::minMaxLoc(cv::abs(many - two), nullptr, &diff);
  EXPECT_LT(diff, 2e-3 * peak) << diff << " vs peak " << peak;
}
