// import gaze --align clock: the clocks files carry (a drive's from Udacity names or DATAD, Pupil's
// info.player.json, the Tobii SDK's system_time_stamp, a Tobii Studio header), lined up without a
// hand-found offset; zones asked for when one clock is UTC and the other local; recordings that
// were not made together refused with both clocks' spans. Dates are checked against libc's timegm.
#include <gtest/gtest.h>

#include <ctime>
#include <nlohmann/json.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/drive_writer.hpp"
#include "core/import/clock.hpp"
#include "core/import/datad_drive.hpp"
#include "core/import/gaze_import.hpp"
#include "core/import/udacity.hpp"
#include "tests/import/import_test_support.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

double timegm_of(int y, int mo, int d, int h, int mi, int s) {
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  tm.tm_sec = s;
  return static_cast<double>(timegm(&tm));
}

// A fixture drive (40 frames at 10 fps) whose clock says t = 0 is `t0` in `zone`.
fs::path drive_with_clock(const fs::path& dir, double t0, const std::string& zone) {
  fixture::FixtureOptions o;
  o.gaze = false;
  o.kind = FrameKind::none;
  fixture::write_fixture_drive(dir, o);
  Problems p;
  DriveMeta m = Drive::open(dir, p).meta();
  m.extra["clock"] = to_json(make_clock(t0, zone, "the test"));
  write_drive_json(dir, m);
  return dir;
}

TEST(Clock, DatesAndTimesOfTobiiStudioHeaders) {
  auto c = clock_from_date_time("3/12/2012", "13:13:39:000");
  ASSERT_TRUE(c);
  EXPECT_EQ(c->t0_s, timegm_of(2012, 3, 12, 13, 13, 39));
  ASSERT_TRUE(c->other_t0_s);
  EXPECT_EQ(*c->other_t0_s, timegm_of(2012, 12, 3, 13, 13, 39));
  EXPECT_EQ(clock_from_date_time("2012-03-12", "13:13:39.250")->t0_s, timegm_of(2012, 3, 12, 13, 13, 39) + 0.25);
  EXPECT_EQ(clock_from_date_time("25/12/2012", "00:00:01")->t0_s, timegm_of(2012, 12, 25, 0, 0, 1));
  EXPECT_EQ(clock_from_date_time("12.03.2012", "08:00:00")->t0_s, timegm_of(2012, 3, 12, 8, 0, 0));
  EXPECT_FALSE(clock_from_date_time("13/13/2012", "08:00:00"));
  EXPECT_FALSE(clock_from_date_time("3/12/2012", "25:00:00"));
  EXPECT_EQ(clock_text(timegm_of(2016, 12, 1, 13, 36, 26) + 0.302, "local"), "2016-12-01 13:36:26.302 local");
  EXPECT_EQ(*parse_zone_offset("+01:00"), 3600);
  EXPECT_EQ(*parse_zone_offset("-05:30"), -19800);
  EXPECT_FALSE(parse_zone_offset("1:00"));
}

// Pupil time 100.000 s is Unix 1,600,000,010 s (info.player.json); the drive's t = 0 is Unix
// 1,600,000,008 s: the first sample lands at t = 2 s.
TEST(AlignClock, PupilInfoPlayerJsonOnADriveWithAUtcClock) {
  test::TempDir tmp;
  const fs::path rec = tmp / "rec", exp = rec / "exports" / "000";
  fs::create_directories(exp);
  test::write_text(exp / "gaze_positions.csv", test::fixture_text("pupil_new.csv"));
  test::write_text(rec / "info.player.json",
                   R"({"start_time_system_s": 1600000000.0, "start_time_synced_s": 90.0, "recording_name": "r"})");
  const fs::path d = drive_with_clock(tmp / "D", 1600000008.0, "utc");
  GazeImportOptions g;
  g.format = GazeFormat::pupil;
  g.file = exp / "gaze_positions.csv";
  g.drive = d;
  g.alignment.align = GazeAlign::clock;
  const ImportReport r = import_gaze(g);
  EXPECT_NE(r.alignment.find("info.player.json start_time_system_s"), std::string::npos) << r.alignment;
  Problems p;
  Drive after = Drive::open(d, p);
  ASSERT_FALSE(after.gaze().empty());
  EXPECT_NEAR(after.gaze().front().t, 2.0, 1e-6);
  // A local drive clock needs the zone: refused without it, shifted by it with it.
  const fs::path local = drive_with_clock(tmp / "L", 1600000008.0 + 3600, "local");
  g.drive = local;
  EXPECT_NE(test::refusal([&] { import_gaze(g); }).find("--clock-zone"), std::string::npos);
  g.alignment.zone_offset_s = 3600;
  import_gaze(g);
  EXPECT_NEAR(Drive::open(local, p).gaze().front().t, 2.0, 1e-6);
}

TEST(AlignClock, TobiiStudioHeaderAndAnAmbiguousDate) {
  test::TempDir tmp;
  std::string tsv = test::fixture_text("tobii_studio.tsv");
  tsv = test::replace_all(tsv, "Recording date: 3/12/2012\n",
                          "Recording date: 3/12/2012\nRecording time: 13:13:39:000\n");
  const std::string file = test::write_variant(tmp, "s.tsv", tsv);
  // The drive started 2 s before the recording on 3 December (the date read day first).
  const fs::path d = drive_with_clock(tmp / "D", timegm_of(2012, 12, 3, 13, 13, 37), "local");
  GazeImportOptions g;
  g.format = GazeFormat::tobii_tsv;
  g.file = file;
  g.drive = d;
  g.alignment.align = GazeAlign::clock;
  const ImportReport r = import_gaze(g);
  EXPECT_NE(r.alignment.find("day first"), std::string::npos) << r.alignment;
  Problems p;
  EXPECT_NEAR(Drive::open(d, p).gaze().front().t, 2.0, 1e-6);
}

TEST(AlignClock, FilesWithoutAClockAreRefusedWithTheWayOut) {
  test::TempDir tmp;
  const fs::path d = drive_with_clock(tmp / "D", 1600000008.0, "utc");
  GazeImportOptions g;
  g.format = GazeFormat::dreyeve;
  g.file = test::fixture_path("dreyeve_etg.txt");
  g.drive = d;
  g.alignment.align = GazeAlign::clock;
  EXPECT_NE(test::refusal([&] { import_gaze(g); }).find("carries its clock"), std::string::npos);
  fixture::FixtureOptions o;
  o.gaze = false;
  o.kind = FrameKind::none;
  fixture::write_fixture_drive(tmp / "N", o);
  g.drive = tmp / "N";
  g.format = GazeFormat::pupil;
  g.file = test::fixture_path("pupil_new.csv");
  const std::string why = test::refusal([&] { import_gaze(g); });
  EXPECT_TRUE(why.find("carries its clock") != std::string::npos || why.find("records its clock") != std::string::npos)
      << why;
}

// The real files: the Udacity frames (2016-12-01, names) and the Tobii 4C samples (2019-08-01,
// system_time_stamp) carry clocks, which say they were not recorded together; DATAD's drive and
// its own gaze share one, which puts the gaze where --align time does.
TEST(AlignClock, RealRecordings) {
  const char* env = std::getenv("GAZEDROP_REALDATA");
  const fs::path real = env ? fs::path(env) : fs::path(GAZEDROP_REALDATA);
  if (!fs::exists(real / "udacity" / "driving_log.csv") || !fs::exists(real / "tobii" / "4Ctest.csv") ||
      !fs::exists(real / "datad" / "feature_0.csv"))
    GTEST_SKIP() << real << " lacks udacity/, tobii/4Ctest.csv or datad/ (../shared/realdata beside the source tree)";
  test::TempDir tmp;
  UdacityOptions u;
  u.log = real / "udacity" / "driving_log.csv";
  u.out = tmp / "U";
  import_udacity(u);
  Problems p;
  auto clock = drive_clock(Drive::open(u.out, p).meta());
  ASSERT_TRUE(clock);
  EXPECT_EQ(clock->zone, "local");
  EXPECT_EQ(clock_text(clock->t0_s, "local").substr(0, 10), "2016-12-01");
  GazeImportOptions g;
  g.format = GazeFormat::tobii;
  g.file = real / "tobii" / "4Ctest.csv";
  g.drive = u.out;
  g.alignment.align = GazeAlign::clock;
  g.alignment.zone_offset_s = 0;
  const std::string why = test::refusal([&] { import_gaze(g); });
  EXPECT_NE(why.find("not recorded together"), std::string::npos) << why;
  EXPECT_NE(why.find("2019-08-01"), std::string::npos) << why;
  EXPECT_NE(why.find("2016-12-01"), std::string::npos) << why;

  DatadDriveOptions dd;
  dd.file = real / "datad" / "feature_0.csv";
  dd.out = tmp / "DD";
  dd.frame_size = FrameSize{5760, 1010};
  import_datad_drive(dd);
  const std::vector<GazeSample> own = Drive::open(dd.out, p).gaze();
  GazeImportOptions gd_;
  gd_.format = GazeFormat::datad;
  gd_.file = dd.file;
  gd_.drive = dd.out;
  gd_.alignment.align = GazeAlign::clock;
  gd_.read.frame_size = FrameSize{5760, 1010};
  gd_.force = true;
  import_gaze(gd_);
  const std::vector<GazeSample> by_clock = Drive::open(dd.out, p).gaze();
  ASSERT_EQ(own.size(), by_clock.size());
  for (std::size_t i = 0; i < own.size(); i += 50) EXPECT_NEAR(own[i].t, by_clock[i].t, 1e-6) << i;
}

}  // namespace
