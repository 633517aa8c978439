// `gazedrop import udacity` and `gazedrop import gaze` as a user runs them: reports on stdout (text
// and --json), refusals on stderr with exit 1, usage errors with exit 2, the TUI's lock respected.
#include <unistd.h>

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/drive/drive.hpp"
#include "core/drive/drive_lock.hpp"
#include "tests/import/import_test_support.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
using namespace gd::test;
namespace fs = std::filesystem;

namespace {

// A four-frame Udacity recording: rec/driving_log.csv and rec/IMG/center_*.jpg.
fs::path write_recording(const TempDir& tmp) {
  fs::path rec = tmp / "rec";
  fs::create_directories(rec / "IMG");
  std::string log = "center,left,right,steering,throttle,brake,speed\n";
  const char* stamps[] = {"2016_12_01_13_30_48_287", "2016_12_01_13_30_48_387", "2016_12_01_13_30_48_490",
                          "2016_12_01_13_30_48_590"};
  for (int i = 0; i < 4; ++i) {
    std::string name = std::string("center_") + stamps[i] + ".jpg";
    cv::imwrite((rec / "IMG" / name).string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar(50 * i, 90, 120)));
    log += "IMG/" + name + ", IMG/left_" + stamps[i] + ".jpg, IMG/right_" + stamps[i] + ".jpg, " +
           std::to_string(0.1 * i) + ", 0.9, 0, 30\n";
  }
  write_text(rec / "driving_log.csv", log);
  return rec / "driving_log.csv";
}

// A Udacity recording paused once: 8 frames 100 ms apart, 5.3 s without frames, 4 more.
fs::path write_paused_recording(const TempDir& tmp) {
  fs::path rec = tmp / "paused";
  fs::create_directories(rec / "IMG");
  std::string log;
  long ms = 48287;  // 13:30:48.287
  for (int i = 0; i < 12; ++i) {
    if (i == 8) ms += 5300 - 100;
    char stamp[64];
    std::snprintf(stamp, sizeof stamp, "2016_12_01_13_%02ld_%02ld_%03ld", 30 + ms / 60000, (ms / 1000) % 60, ms % 1000);
    const std::string name = std::string("center_") + stamp + ".jpg";
    cv::imwrite((rec / "IMG" / name).string(), cv::Mat(16, 32, CV_8UC3, cv::Scalar(20 * i, 90, 120)));
    log += "IMG/" + name + ", IMG/l.jpg, IMG/r.jpg, " + std::to_string(0.01 * i) + ", 0.9, 0, 30\n";
    ms += 100;
  }
  write_text(rec / "driving_log.csv", log);
  return rec / "driving_log.csv";
}

TEST(CliImport, UdacityGapsAreReportedAndSplitGapsMakesOneDrivePerStretch) {
  TempDir tmp;
  const fs::path log = write_paused_recording(tmp);
  auto r = gazedrop("import udacity " + q(log) + " --out " + q(tmp / "one"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "1 gap longer than 5 frame steps (0.500 s): 5.3 s before line 9")) << r.out;
  EXPECT_TRUE(contains(r.out, "--split-gaps S makes one drive per continuous stretch")) << r.out;

  r = gazedrop("import udacity " + q(log) + " --out " + q(tmp / "part") + " --split-gaps 1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(tmp / "part"));
  Problems p;
  Drive a = Drive::open(tmp / "part-1", p), b = Drive::open(tmp / "part-2", p);
  EXPECT_TRUE(p.empty()) << p.str();
  ASSERT_EQ(a.frame_count(), 8);
  ASSERT_EQ(b.frame_count(), 4);
  EXPECT_DOUBLE_EQ(b.frames()[0].t, 0.0);  // each stretch starts at its own t = 0
  EXPECT_NEAR(b.frames()[3].t, 0.3, 1e-12);
  EXPECT_NEAR(b.frames()[0].steering, 0.08 * 25, 1e-9);  // the log's 9th row
  EXPECT_EQ(a.meta().name, "part-1");
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["written"], 12);
  bool listed = false;
  for (const auto& n : j["notes"]) listed = listed || contains(n.get<std::string>(), "--split-gaps 1: 2 drives");
  EXPECT_TRUE(listed) << r.out;
}

TEST(CliImport, UdacityThenSyntheticPupilGazeThatInfoValidates) {
  TempDir tmp;
  fs::path log = write_recording(tmp);
  fs::path d = tmp / "drives" / "udacity_01";
  auto r = gazedrop("import udacity " + q(log) + " --out " + q(d));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "rows       4 read, 0 rejected")) << r.out;
  EXPECT_TRUE(contains(r.out, "frames     4 written")) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
  r = gazedrop("import gaze --format pupil " + q(fixture_path("pupil_new.csv")) + " --drive " + q(d) + " --synthetic");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "samples    10 written, 6 valid (60.0%)")) << r.out;
  EXPECT_TRUE(contains(r.out, "1 confidence below 0.6 (line 4)")) << r.out;
  EXPECT_TRUE(contains(r.out, "pairing    synthetic")) << r.out;
  EXPECT_TRUE(contains(r.out, "4 of 4 frames have a valid sample")) << r.out;
  r = gazedrop("info " + q(d));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out, "100.0% of frames covered (Pupil Labs (Pupil Player export), synthetic)")) << r.out;
  EXPECT_TRUE(contains(r.out, "problems   none")) << r.out;
  auto j = nlohmann::json::parse(gazedrop("info --json " + q(d)).out);
  EXPECT_EQ(j["drive"]["gaze_device"]["pairing"], "synthetic");
}

TEST(CliImport, AllInvalidTobiiSamplesAreRefusedSayingWhyAlsoInJson) {
  // As Tobii Studio's P63 export: every row validity 4 on both eyes, the gaze point (0, 0).
  TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  std::string tsv =
      "Recording resolution: 1280 x 1024\n\nRecordingTimestamp\tGazePointX (ADCSpx)\tGazePointY "
      "(ADCSpx)\tValidityLeft\tValidityRight\n";
  for (int i = 0; i < 50; ++i) tsv += std::to_string(i * 17) + "\t0\t0\t4\t4\n";
  const std::string file = write_variant(tmp, "p63.tsv", tsv);
  const std::string before = read_text(tmp / "d" / "gaze.csv");
  auto r = gazedrop("import gaze --format tobii-tsv " + q(file) + " --drive " + q(tmp / "d") + " --force");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "every one of the 50 samples is invalid (validity 4 on both eyes (not found): 50)"))
      << r.err;
  EXPECT_FALSE(contains(r.err, "--offset")) << "not a question of alignment:\n" << r.err;
  auto j = gazedrop("import gaze --format tobii-tsv " + q(file) + " --drive " + q(tmp / "d") + " --force --json");
  EXPECT_EQ(j.exit_code, 1);
  auto out = nlohmann::json::parse(j.out);
  EXPECT_EQ(out["ok"], false);
  ASSERT_EQ(out["problems"].size(), 1u) << j.out;
  EXPECT_TRUE(contains(out["problems"][0]["message"], "every one of the 50 samples is invalid")) << j.out;
  EXPECT_EQ(out["problems"][0]["file"], file);
  EXPECT_EQ(read_text(tmp / "d" / "gaze.csv"), before) << "a refused import changed the drive";
}

TEST(CliImport, PupilSamplesAreCountedUnderEveryReasonThatApplies) {
  TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  const std::string file = write_variant(tmp, "g.csv",
                                         "gaze_timestamp,world_index,confidence,norm_pos_x,norm_pos_y\n"
                                         "0.00,0,0.99,0.5,0.5\n"
                                         "0.05,0,0.30,1.5,0.5\n"   // below 0.6 and outside
                                         "0.10,1,0.30,0.5,0.5\n"   // below 0.6
                                         "0.15,1,0.99,-0.5,0.5\n"  // outside
                                         "0.20,2,0.99,0.4,0.4\n");
  auto r = gazedrop("import gaze --format pupil " + q(file) + " --drive " + q(tmp / "d") + " --force --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["valid"], 2);
  std::map<std::string, long> counts;
  for (const auto& x : j["invalid"]) counts[x["reason"]] = x["count"];
  EXPECT_EQ(counts["confidence below 0.6"], 2);
  EXPECT_EQ(counts["outside the world frame"], 2);
  auto text = gazedrop("import gaze --format pupil " + q(file) + " --drive " + q(tmp / "d") + " --force");
  EXPECT_TRUE(contains(text.out, "(a sample is counted under every reason that applies)")) << text.out;
}

TEST(CliImport, DatadMakesADriveWithoutFramesThatInfoAndExportRead) {
  TempDir tmp;
  const fs::path d = tmp / "datad_01";
  auto r = gazedrop("import datad " + q(fixture_path("datad_feature.csv")) + " --out " + q(d) +
                    " --frame-size 5760x1010 --steering-scale 50");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(contains(r.out, "frames     5 written")) << r.out;
  EXPECT_TRUE(contains(r.out, "steering: steer * 50 = road-wheel degrees")) << r.out;
  auto info = gazedrop("info " + q(d));
  EXPECT_EQ(info.exit_code, 0) << info.out << info.err;
  EXPECT_TRUE(contains(info.out, "5 none 5760x1010")) << info.out;
  EXPECT_TRUE(contains(info.out, "problems   none")) << info.out;
  Problems p;
  Drive drive = Drive::open(d, p);
  EXPECT_DOUBLE_EQ(drive.frames()[0].steering, 0.0044 * 50);
  EXPECT_FLOAT_EQ(drive.gaze()[0].x, 0.5f);  // 2880 / 5760
  // The timeline and the tables export; overlays need frames and say so.
  auto ex = gazedrop("export " + q(d) + " --out " + q(tmp / "ex"));
  EXPECT_EQ(ex.exit_code, 0) << ex.err;
  EXPECT_TRUE(fs::exists(tmp / "ex" / "datad_01_frames.csv"));
  auto ov = gazedrop("export " + q(d) + " --frames 0-1 --what overlay --out " + q(tmp / "ex2"));
  EXPECT_EQ(ov.exit_code, 1);
  EXPECT_TRUE(contains(ov.err, "this drive has no images")) << ov.err;
  // --force never deletes labels: a reviewer's segments on a drive without frames stay.
  test::write_text(d / "labels.json", R"({"format": "gazedrop-labels/1", "generation": 1, "segments": []})");
  auto again = gazedrop("import datad " + q(fixture_path("datad_feature.csv")) + " --out " + q(d) +
                        " --frame-size 5760x1010 --force");
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_TRUE(contains(again.err, "which --force would delete")) << again.err;
  EXPECT_TRUE(fs::exists(d / "labels.json"));
  EXPECT_TRUE(fs::exists(d / "frames.csv"));
  // --frame-size is required: the screen's size is not in the file.
  auto none = gazedrop("import datad " + q(fixture_path("datad_feature.csv")) + " --out " + q(tmp / "x"));
  EXPECT_EQ(none.exit_code, 2) << none.err;
}

TEST(CliImport, JsonReports) {
  TempDir tmp;
  fs::path log = write_recording(tmp);
  auto r = gazedrop("import udacity --json " + q(log) + " --out " + q(tmp / "d"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["importer"], "udacity");
  EXPECT_EQ(j["rows_read"], 4);
  EXPECT_EQ(j["written"], 4);
  EXPECT_DOUBLE_EQ(j["drive_rate_hz"].get<double>(), 10.0);
  r = gazedrop("import gaze --json --format tobii " + q(fixture_path("tobii_sdk.csv")) + " --drive " + q(tmp / "d"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows_read"], 9);
  EXPECT_EQ(j["rows_rejected"], 1);
  EXPECT_EQ(j["rejected"][0]["reason"], "truncated last row");
  EXPECT_EQ(j["rejected"][0]["first_lines"][0], 10);
  EXPECT_EQ(j["valid"], 6);
  EXPECT_EQ(j["pairing"], "recorded");
  EXPECT_EQ(j["overlap"]["frames_covered"], 4);
  EXPECT_NEAR(j["rate_hz"].get<double>(), 90.0, 0.01);
}

TEST(CliImport, RefusedWhileTheTuiHoldsTheLock) {
  TempDir tmp;
  fs::path log = write_recording(tmp);
  ASSERT_EQ(gazedrop("import udacity " + q(log) + " --out " + q(tmp / "d")).exit_code, 0);
  DriveLock held = DriveLock::acquire(tmp / "d");
  auto r = gazedrop("import gaze --format pupil " + q(fixture_path("pupil_new.csv")) + " --drive " + q(tmp / "d"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "the drive is being edited by another gazedrop (pid " + std::to_string(::getpid()) + ")"))
      << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(tmp / "d" / "gaze.csv"));
}

TEST(CliImport, BadInputExitsOneWithTheMessageOnStderr) {
  TempDir tmp;
  fs::path log = write_recording(tmp);
  ASSERT_EQ(gazedrop("import udacity " + q(log) + " --out " + q(tmp / "d")).exit_code, 0);
  auto r = gazedrop("import gaze --format pupil " + q(fixture_path("dreyeve_etg.txt")) + " --drive " + q(tmp / "d"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "dreyeve_etg.txt:1: header: expected a header with gaze_timestamp")) << r.err;
  EXPECT_TRUE(contains(r.err, "this looks like a DR(eye)VE etg_samples.txt (--format dreyeve)")) << r.err;
  r = gazedrop("import udacity " + q(log) + " --out " + q(tmp / "d"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "the folder is not empty (use --force")) << r.err;
  r = gazedrop("import gaze --format pupil " + q(tmp / "missing.csv") + " --drive " + q(tmp / "d"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(contains(r.err, "missing.csv")) << r.err;
}

TEST(CliImport, UsageErrorsExitTwoAndHelpNamesTheFlags) {
  EXPECT_EQ(gazedrop("import").exit_code, 2);
  EXPECT_EQ(gazedrop("import udacity log.csv").exit_code, 2);                        // no --out
  EXPECT_EQ(gazedrop("import gaze x.csv --drive d").exit_code, 2);                   // no --format
  EXPECT_EQ(gazedrop("import gaze --format eyelink x.csv --drive d").exit_code, 2);  // unknown format
  EXPECT_EQ(gazedrop("import gaze --format dreyeve x --drive d --frame-size 960").exit_code, 2);
  EXPECT_EQ(gazedrop("import gaze --format pupil x --drive d --min-confidence 2").exit_code, 2);
  EXPECT_EQ(gazedrop("import gaze --format pupil x --drive d --align frames").exit_code, 2);
  EXPECT_EQ(gazedrop("import udacity log.csv --out d --camera top").exit_code, 2);
  auto r = gazedrop("import gaze --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--format", "--drive", "--align", "--clock-zone", "--offset", "--rate", "--frame-size",
                           "--min-confidence", "--synthetic", "--force", "--json"})
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r.out;
  EXPECT_TRUE(contains(r.out, "\"pairing\": \"synthetic\"")) << r.out;
  r = gazedrop("import udacity --help");
  for (const char* flag : {"--out", "--camera", "--steering-scale", "--skip-missing", "--force", "--fps", "--json"})
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r.out;
  r = gazedrop("import video --help");
  for (const char* flag : {"--out", "--steering", "--steering-column", "--steering-unit", "--time-column", "--fps",
                           "--offset", "--speed-column", "--overtake-column", "--json"})
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r.out;
  r = gazedrop("import dreyeve --help");
  for (const char* flag : {"--out", "--wheelbase", "--track", "--force", "--json"})
    EXPECT_TRUE(contains(r.out, flag)) << flag << "\n" << r.out;
  EXPECT_EQ(gazedrop("import video").exit_code, 2);
  EXPECT_EQ(gazedrop("import video v.mp4 --out d --steering-unit").exit_code, 2);
  EXPECT_EQ(gazedrop("import gaze --format pupil x --drive d --align clock --clock-zone 1h").exit_code, 2);
}

}  // namespace
