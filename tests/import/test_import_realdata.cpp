// The importers on the real public recordings in ../shared/realdata (see its README), skipped with a
// message when that folder is absent. The expected counts were taken from the files with awk, an
// independent reading: e.g. Pupil valid = rows with confidence >= 0.6 and norm_pos in [0,1].
#include <cmath>
#include <cstdlib>

#include "core/gaze/gaze_map.hpp"
#include "core/import/datad_drive.hpp"
#include "core/import/udacity.hpp"
#include "core/labels/drive_summary.hpp"
#include "tests/import/import_test_support.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
using namespace gd::test;
namespace fs = std::filesystem;

namespace {

// The compiled-in location; the environment variable GAZEDROP_REALDATA overrides it (e.g. to check the skips).
const fs::path kReal = std::getenv("GAZEDROP_REALDATA") ? std::getenv("GAZEDROP_REALDATA") : GAZEDROP_REALDATA;

#define REQUIRE_REALDATA(sub)                                        \
  if (!fs::exists(kReal / sub))                                      \
  GTEST_SKIP() << "no real recordings at " << (kReal / sub).string() \
               << " (../shared/realdata beside the source tree); skipped"

// A drive without images and gaze, long enough for the recording.
fs::path empty_drive(const TempDir& tmp, double seconds) {
  fixture::FixtureOptions o;
  o.gaze = false;
  o.kind = FrameKind::none;
  o.fps = 10;
  o.frames = static_cast<long>(seconds * 10) + 1;
  o.overtake = {};
  return fixture::write_fixture_drive(tmp / "drive", o);
}

// Imports, reopens the drive, and checks what every format shares: counts, valid fraction, the
// coordinate range, and that the drive's own summary (another implementation) sees the same coverage.
Drive import_and_open(GazeImportOptions o, ImportReport& rep) {
  rep = import_gaze(o);
  Problems p;
  Drive d = Drive::open(o.drive, p);
  EXPECT_EQ(p.warning_count(), 0u) << p.str();
  EXPECT_EQ(static_cast<long>(d.gaze().size()), rep.written);
  long valid = 0;
  for (const auto& s : d.gaze()) {
    if (!s.valid) continue;
    ++valid;
    EXPECT_TRUE(s.x >= 0 && s.x <= 1 && s.y >= 0 && s.y <= 1) << s.t;
  }
  EXPECT_EQ(valid, rep.valid);
  DriveSummary sum = summarize(d, {});
  EXPECT_NEAR(sum.gaze_coverage,
              static_cast<double>(rep.overlap->frames_covered) / static_cast<double>(d.frame_count()), 1e-12);
  return d;
}

TEST(RealData, PupilPlayerExport) {
  REQUIRE_REALDATA("pupil/gaze_positions.csv");
  TempDir tmp;
  GazeImportOptions o;
  o.format = GazeFormat::pupil;
  o.file = kReal / "pupil/gaze_positions.csv";
  o.drive = empty_drive(tmp, 40);
  ImportReport rep;
  Drive d = import_and_open(o, rep);
  EXPECT_EQ(rep.rows_read, 9302);
  EXPECT_EQ(rep.rejected.total(), 0);
  EXPECT_EQ(rep.written, 9302);
  EXPECT_EQ(rep.valid, 7874);
  EXPECT_EQ(rep.invalid.count("outside the world frame"), 272);
  // Every sample below 0.6 (awk -F, 'NR>1 && $3<0.6' counts 1374), also the 218 of them outside.
  EXPECT_EQ(rep.invalid.count("confidence below 0.6"), 1374);
  EXPECT_NEAR(rep.rate_hz, 9301 / (1255.416875 - 1216.218711), 1e-6);  // ~237.3 Hz
  EXPECT_NEAR(rep.median_interval_s, 0.004, 0.0002);
  // The first row: norm_pos (0.46200690434431324, 0.285159265953997) from the bottom-left.
  EXPECT_FLOAT_EQ(d.gaze()[0].x, 0.46200690434431324f);
  EXPECT_FLOAT_EQ(d.gaze()[0].y, static_cast<float>(1 - 0.285159265953997));
  EXPECT_NEAR(d.gaze().back().t, 1255.416875 - 1216.218711, 1e-9);
  EXPECT_EQ(d.meta().gaze->device, "Pupil Labs (Pupil Player export)");

  // By world frame: world_index 347 .. 1396 onto drive frames 0 .. 1049 (10 fps beyond the drive).
  o.alignment.align = GazeAlign::index;
  o.force = true;
  rep = import_gaze(o);
  Problems p;
  Drive di = Drive::open(o.drive, p);
  EXPECT_NEAR(di.gaze().back().t, 104.9 + 0.1 * 3.0 / 4, 1e-9);  // the last of the 4 samples of world frame 1396
  EXPECT_EQ(rep.overlap->frames_covered, 401);
}

TEST(RealData, TobiiProSdkCsv) {
  REQUIRE_REALDATA("tobii/4Ctest.csv");
  TempDir tmp;
  GazeImportOptions o;
  o.format = GazeFormat::tobii;
  o.file = kReal / "tobii/4Ctest.csv";
  o.drive = empty_drive(tmp, 6);
  ImportReport rep;
  Drive d = import_and_open(o, rep);
  EXPECT_EQ(rep.rows_read, 454);  // "\r\r\n" line ends; the last row is cut short
  EXPECT_EQ(rep.rejected.count("truncated last row"), 1);
  EXPECT_EQ(rep.rejected.items()[0].first_lines, std::vector<long>{455});
  EXPECT_EQ(rep.written, 453);
  EXPECT_EQ(rep.valid, 374);
  EXPECT_EQ(rep.invalid.count("outside the display area"), 78);  // the driver looked below the display
  EXPECT_EQ(rep.invalid.count("neither eye valid"), 1);
  EXPECT_NEAR(rep.rate_hz, 90.0647, 0.001);  // a Tobii 4C at ~90 Hz
  EXPECT_NEAR(rep.median_interval_s, 0.011103, 1e-6);
  EXPECT_NEAR(d.gaze()[0].x, (0.10997918248176575 + 0.13755352795124054) / 2, 1e-7);  // both eyes averaged
  EXPECT_NEAR(d.gaze()[0].y, (0.6441805958747864 + 0.6365429759025574) / 2, 1e-7);
}

TEST(RealData, TobiiFixationFileCoversEachFixation) {
  REQUIRE_REALDATA("tobii/4Ctest_fixation.csv");
  TempDir tmp;
  GazeImportOptions o;
  o.format = GazeFormat::tobii;
  o.file = kReal / "tobii/4Ctest_fixation.csv";
  o.drive = empty_drive(tmp, 60);
  ImportReport rep;
  Drive d = import_and_open(o, rep);
  // awk -F, counts 14 fixations (3200 ms in all) and 14 saccades.
  EXPECT_EQ(rep.rows_read, 28);
  EXPECT_EQ(rep.rejected.count("a saccade (not a gaze position)"), 14);
  EXPECT_EQ(rep.valid, rep.written);
  EXPECT_GE(rep.written, 3200 / 20 + 14);  // every 20 ms or less, both ends
  // The first fixation: (49.356..%, 43.351..%) from 1564666170.50 to .74 s (t 0 .. 0.24).
  EXPECT_NEAR(d.gaze()[0].x, 0.4935627119696659, 1e-7);
  EXPECT_NEAR(d.gaze()[0].y, 0.4335193504457889, 1e-7);
  long in_first = 0;
  for (const auto& g : d.gaze())
    in_first += g.t <= 0.24 + 1e-6 && g.x == d.gaze()[0].x;  // 1e-6: t is aligned from 1.56e9 s
  EXPECT_EQ(in_first, 13);                                   // 240 ms: 12 steps of 20 ms, both ends
  // In the recording's gaze file the 4C's points during that fixation are near (0.52, 0.44): percent it is.
}

TEST(RealData, DreyeveEtgSamples) {
  REQUIRE_REALDATA("dreyeve/01/etg_samples.txt");
  TempDir tmp;
  GazeImportOptions o;
  o.format = GazeFormat::dreyeve;
  o.file = kReal / "dreyeve/01/etg_samples.txt";
  o.drive = empty_drive(tmp, 301);
  ImportReport rep;
  Drive d = import_and_open(o, rep);
  EXPECT_EQ(rep.rows_read, 18070);
  EXPECT_EQ(rep.rejected.total(), 0);
  EXPECT_EQ(rep.valid, 17402);
  EXPECT_EQ(rep.invalid.count("blink"), 635);
  EXPECT_EQ(rep.invalid.count("outside the glasses' video frame"), 33);
  EXPECT_NEAR(rep.rate_hz, 18069 / (300 + 1.0 / 60), 1e-9);  // ~60.2 Hz: 60 Hz glasses
  EXPECT_NEAR(rep.median_interval_s, 1.0 / 60, 1e-12);
  EXPECT_FLOAT_EQ(d.gaze()[0].x, static_cast<float>(313.81 / 960));
  EXPECT_FLOAT_EQ(d.gaze()[0].y, static_cast<float>(256.40 / 720));
  EXPECT_GT(rep.overlap->frames_covered, 0.95 * d.frame_count());
}

TEST(RealData, DatadFeatureCsv) {
  REQUIRE_REALDATA("datad/feature_0.csv");
  TempDir tmp;
  GazeImportOptions o;
  o.format = GazeFormat::datad;
  o.file = kReal / "datad/feature_0.csv";
  o.drive = empty_drive(tmp, 9);
  o.read.frame_size = FrameSize{5760, 1010};
  ImportReport rep;
  Drive d = import_and_open(o, rep);
  EXPECT_EQ(rep.rows_read, 562);
  EXPECT_EQ(rep.valid, 562);
  EXPECT_NEAR(rep.rate_hz, 561 / (1721721824.436 - 1721721816.442), 1e-6);  // ~70 Hz
  EXPECT_FLOAT_EQ(d.gaze()[0].x, static_cast<float>(2893.568319973733 / 5760));
}

TEST(RealData, DatadBecomesADriveWithoutFrames) {
  REQUIRE_REALDATA("datad/feature_0.csv");
  TempDir tmp;
  DatadDriveOptions o;
  o.file = kReal / "datad/feature_0.csv";
  o.out = tmp / "datad_01";
  o.frame_size = FrameSize{5760, 1010};
  ImportReport rep = import_datad_drive(o);
  EXPECT_EQ(rep.rows_read, 562);
  EXPECT_EQ(rep.written, 562);
  Problems p;
  Drive d = Drive::open(o.out, p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_FALSE(d.has_images());
  EXPECT_EQ(d.frame_count(), 562);
  EXPECT_EQ(d.meta().width, 5760);
  EXPECT_NEAR(d.meta().fps, 561 / (1721721824.436 - 1721721816.442), 1e-6);  // the mean rate, ~70 fps
  // The first row: time 1721721816.442, steering 0.00439453125, main_car_speed 49.984411250549385 km/h.
  EXPECT_DOUBLE_EQ(d.frames()[0].t, 0.0);
  EXPECT_DOUBLE_EQ(d.frames()[0].steering, 0.00439453125 * 70);
  EXPECT_NEAR(d.frames()[0].speed, 49.984411250549385 / 3.6, 1e-12);
  EXPECT_NEAR(d.frames().back().t, 1721721824.436 - 1721721816.442, 1e-6);
  ASSERT_EQ(d.gaze().size(), 562u);
  EXPECT_FLOAT_EQ(d.gaze()[0].x, static_cast<float>(2893.568319973733 / 5760));
  EXPECT_EQ(d.meta().extra["import"]["tor_rows"], 562);  // awk -F, 'NR>1 && $5=="1"': every row
}

TEST(RealData, UdacitySampleWithPupilGazeShowsGazeMapsOnItsFrames) {
  REQUIRE_REALDATA("udacity/driving_log.csv");
  REQUIRE_REALDATA("pupil/gaze_positions.csv");
  TempDir tmp;
  // A copy, so that the drive's hard links point into the temp folder and never at the shared files.
  fs::copy(kReal / "udacity", tmp / "udacity", fs::copy_options::recursive);
  UdacityOptions u;
  u.log = tmp / "udacity" / "driving_log.csv";
  u.out = tmp / "udacity_01";
  ImportReport rep = import_udacity(u);
  EXPECT_EQ(rep.rows_read, 300);
  EXPECT_EQ(rep.written, 300);
  EXPECT_TRUE(rep.notes.empty());
  EXPECT_NEAR(rep.drive_rate_hz, 1000.0 / 101, 1e-9);  // the median step of the names' times is 101 ms
  Problems p;
  Drive d = Drive::open(u.out, p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_EQ(d.frame_count(), 300);
  EXPECT_EQ(d.meta().width, 320);
  EXPECT_EQ(d.meta().height, 160);
  EXPECT_EQ(d.meta().frames, FrameKind::jpg);
  EXPECT_NEAR(d.frames().back().t, (56 * 1000 + 654 - (26 * 1000 + 302)) / 1000.0,
              1e-12);  // 13:36:26.302 .. 13:36:56.654
  EXPECT_DOUBLE_EQ(d.frames()[0].speed, 30.18667 * 0.44704);
  for (const auto& f : d.frames()) EXPECT_LE(std::abs(f.steering), 25.0);
  EXPECT_EQ(d.image(299)->cols, 320);

  GazeImportOptions g;
  g.format = GazeFormat::pupil;
  g.file = kReal / "pupil/gaze_positions.csv";
  g.drive = u.out;
  g.synthetic = true;
  ImportReport grep = import_gaze(g);
  EXPECT_EQ(grep.overlap->frames_covered, 300);
  Problems p2;
  Drive dg = Drive::open(u.out, p2);
  EXPECT_EQ(dg.meta().gaze->pairing, "synthetic");
  for (long f : {10L, 150L, 299L}) {
    RealGaze rg = real_gaze_map(dg, f, 320, 160);
    ASSERT_FALSE(rg.map.empty()) << f;
    EXPECT_GT(rg.points, 50) << f;  // ~237 Hz x 0.5 s, minus the invalid ones
    EXPECT_NEAR(cv::sum(rg.map)[0], 1.0, 1e-4);
    // The map's peak lies near the mean of the window's points.
    auto pts = gaze_points_in_window(dg.gaze(), dg.frames()[static_cast<std::size_t>(f)].t, 0.5);
    double mx = 0, my = 0;
    for (const auto& pt : pts) {
      mx += pt.x;
      my += pt.y;
    }
    mx /= static_cast<double>(pts.size());
    my /= static_cast<double>(pts.size());
    cv::Point peak;
    cv::minMaxLoc(rg.map, nullptr, nullptr, nullptr, &peak);
    EXPECT_NEAR((peak.x + 0.5) / 320, mx, 0.1) << f;
    EXPECT_NEAR((peak.y + 0.5) / 160, my, 0.2) << f;
  }
}

}  // namespace
