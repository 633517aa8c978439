// import dreyeve RUN_DIR: the steering derived from the course against a circle worked out by hand,
// the real run 01 (frames without images, the glasses' frame, NaN courses filled), and a run with
// the roof camera's video and its saliency maps (a video drive with gaze maps; the raw gaze, in
// another camera's pixels, refused onto it).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/drive/drive.hpp"
#include "core/import/dreyeve_drive.hpp"
#include "core/import/gaze_import.hpp"
#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

// A car on a circle of radius R at speed v turns at v / R rad/s; a bicycle model of wheelbase L
// needs a road-wheel angle atan(L / R): 2.8 m on R = 50 m is 3.2052 deg, right for a course that
// increases (clockwise seen from above), across north too.
TEST(DreyeveDrive, SteeringFromTheCourseOfACircle) {
  const double v = 20, R = 50, fps = 25;
  std::vector<double> course, speed;
  for (int i = 0; i < 200; ++i) {
    course.push_back(std::fmod(300 + (v / R) * (i / fps) * 180 / std::numbers::pi, 360));  // passes 360 -> 0
    speed.push_back(v);
  }
  const auto s = steering_from_course(course, speed, fps, 2.8, 12);
  const double want = std::atan(2.8 / R) * 180 / std::numbers::pi;
  EXPECT_NEAR(want, 3.2052, 1e-4);  // atan(0.056) = 0.055942 rad
  for (int i = 0; i < 200; ++i) EXPECT_NEAR(s[static_cast<std::size_t>(i)], want, 1e-9) << i;
  // Turning the other way is negative; standing still is 0.
  for (auto& c : course) c = 360 - c;
  speed[100] = 1;
  const auto l = steering_from_course(course, speed, fps, 2.8, 12);
  EXPECT_NEAR(l[50], -want, 1e-9);
  EXPECT_EQ(l[100], 0);
}

TEST(DreyeveDrive, RealRunWithoutVideoIsAFramelessDriveInTheGlassesFrame) {
  const fs::path run = fs::path(GAZEDROP_REALDATA) / "dreyeve" / "01";
  if (!fs::exists(run / "speed_course_coord.txt")) GTEST_SKIP() << "no " << run;
  test::TempDir tmp;
  DreyeveDriveOptions o;
  o.run_dir = run;
  o.out = tmp / "D";
  const ImportReport r = import_dreyeve_drive(o);
  // awk: 7500 rows, 14 with NaN as the course; etg_samples.txt 18070 rows (docs/importers.md table).
  EXPECT_EQ(r.frames_written, 7500);
  EXPECT_EQ(r.rows_read, 18070);
  EXPECT_EQ(r.valid, 17402);
  bool filled = false;
  for (const auto& n : r.notes) filled = filled || n.find("14 rows have no course (NaN)") != std::string::npos;
  EXPECT_TRUE(filled);
  Problems p;
  Drive d = Drive::open(o.out, p);
  EXPECT_FALSE(d.has_images());
  EXPECT_EQ(d.meta().width, 960);
  EXPECT_EQ(d.meta().fps, 25);
  EXPECT_EQ(d.frame_count(), 7500);
  // Row 1 (frame 0): 034 km/h.
  EXPECT_NEAR(d.frames()[0].speed, 34 / 3.6, 1e-12);
  for (const auto& f : d.frames()) ASSERT_TRUE(std::isfinite(f.steering));
}

// A tiny run: 30 rows, a 64x36 roof video and a saliency video whose blob moves right.
TEST(DreyeveDrive, RunWithTheRoofVideoBecomesAVideoDriveWithGazeMaps) {
  test::TempDir tmp;
  const fs::path run = tmp / "07";
  fs::create_directories(run);
  std::string rows;
  for (int i = 1; i <= 30; ++i)
    rows += (i < 10 ? "00000" : "0000") + std::to_string(i) + "\t050\t" + std::to_string(100 + i) + "\t\t\t\n";
  test::write_text(run / "speed_course_coord.txt", rows);
  test::write_text(run / "etg_samples.txt", "frame_etg frame_gar X Y event_type code\n0 0 480 360 Fixation 1\n");
  cv::VideoWriter g((run / "video_garmin.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    25, cv::Size(64, 36));
  cv::VideoWriter s((run / "video_saliency.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                    25, cv::Size(64, 36));
  for (int i = 0; i < 30; ++i) {
    g.write(cv::Mat(36, 64, CV_8UC3, cv::Scalar(i * 8, 80, 80)));
    cv::Mat m(36, 64, CV_8UC3, cv::Scalar::all(0));
    cv::circle(m, {8 + i * 1, 18}, 6, cv::Scalar::all(255), -1);
    s.write(m);
  }
  g.release();
  s.release();
  DreyeveDriveOptions o;
  o.run_dir = run;
  o.out = tmp / "D";
  const ImportReport r = import_dreyeve_drive(o);
  Problems p;
  Drive d = Drive::open(o.out, p);
  EXPECT_TRUE(d.is_video());
  EXPECT_EQ(d.frame_count(), 30);
  EXPECT_EQ(d.meta().width, 64);
  EXPECT_EQ(d.recorded_gaze_map_count(), 30u);
  EXPECT_EQ(d.image(29)->size(), cv::Size(64, 36));
  bool etg_note = false;
  for (const auto& n : r.notes) etg_note = etg_note || n.find("etg_samples.txt not imported") != std::string::npos;
  EXPECT_TRUE(etg_note);
  // The glasses' raw gaze onto the roof camera's frames is refused, with the way to the maps.
  GazeImportOptions gi;
  gi.format = GazeFormat::dreyeve;
  gi.file = run / "etg_samples.txt";
  gi.drive = o.out;
  gi.alignment.align = GazeAlign::index;
  try {
    import_gaze(gi);
    ADD_FAILURE() << "ETG pixels were placed on the roof camera's frames";
  } catch (const InputError& e) {
    EXPECT_NE(e.problems().str().find("cannot be placed in another camera's frames"), std::string::npos)
        << e.problems().str();
  }
}

}  // namespace
