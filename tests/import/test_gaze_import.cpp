// The shared gaze-import steps: alignment (time and index), overlap and coverage, and the locked
// edit of a drive (gaze.csv and drive.json replaced, every other key kept, refusals leave it as it was).
#include <cmath>

#include "core/drive/drive_lock.hpp"
#include "core/drive/drive_writer.hpp"
#include "tests/import/import_test_support.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
using namespace gd::test;
namespace fs = std::filesystem;

namespace {

RawGaze raw_of(std::vector<std::pair<double, long>> t_index, std::string index_column = "world_index") {
  RawGaze g;
  g.index_column = std::move(index_column);
  g.time_column = "t";
  long line = 2;
  for (auto [t, i] : t_index) g.samples.push_back({t, i, 0.5f, 0.5f, true, line++});
  return g;
}

std::vector<FrameRow> frames_at(std::vector<double> times) {
  std::vector<FrameRow> f;
  for (double t : times) f.push_back({t, 0, 0, false, false});
  return f;
}

TEST(GazeAlign, TimeIsFirstSampleAtZeroScaledAndShifted) {
  RawGaze g = raw_of({{1216.0, 0}, {1216.5, 0}, {1218.0, 0}});
  std::string how;
  auto s = align_gaze(g, frames_at({0, 1}), 10, {}, "f", how);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0].t, 0.0);
  EXPECT_DOUBLE_EQ(s[1].t, 0.5);
  EXPECT_DOUBLE_EQ(s[2].t, 2.0);
  EXPECT_TRUE(contains(how, "t_drive = (t_gaze - 1216 s) * 1 + 0 s (the first sample at the drive's t = 0")) << how;
  GazeAlignment a;
  a.rate = 0.5;
  a.offset_s = 3;
  s = align_gaze(g, frames_at({0, 1}), 10, a, "f", how);
  EXPECT_DOUBLE_EQ(s[1].t, 0.5 * 0.5 + 3);
  EXPECT_DOUBLE_EQ(s[2].t, 2.0 * 0.5 + 3);
  EXPECT_TRUE(s[2].valid);
  EXPECT_FLOAT_EQ(s[2].x, 0.5f);
}

TEST(GazeAlign, IndexSpreadsASamplesFrameOverItsInterval) {
  // world_index 7,7,8,8,8,9 -> drive frames 0,0,1,1,1,2 at t 0, 0.2, 0.5 (irregular frame times).
  RawGaze g = raw_of({{5.0, 7}, {5.1, 7}, {5.2, 8}, {5.3, 8}, {5.4, 8}, {5.5, 9}});
  std::string how;
  GazeAlignment a;
  a.align = GazeAlign::index;
  auto s = align_gaze(g, frames_at({0, 0.2, 0.5}), 5, a, "f", how);
  ASSERT_EQ(s.size(), 6u);
  EXPECT_DOUBLE_EQ(s[0].t, 0.0);
  EXPECT_DOUBLE_EQ(s[1].t, 0.1);
  EXPECT_DOUBLE_EQ(s[2].t, 0.2);
  EXPECT_DOUBLE_EQ(s[3].t, 0.3);
  EXPECT_DOUBLE_EQ(s[4].t, 0.4);
  EXPECT_DOUBLE_EQ(s[5].t, 0.5);  // the last frame; beyond it the drive's fps (5 Hz) gives the interval
  EXPECT_TRUE(contains(how, "world_index 7 + f -> drive frame f")) << how;
  a.offset_s = -0.05;
  s = align_gaze(g, frames_at({0, 0.2, 0.5}), 5, a, "f", how);
  EXPECT_DOUBLE_EQ(s[1].t, 0.05);
}

TEST(GazeAlign, IndexBeyondTheDriveUsesItsFrameRate) {
  RawGaze g = raw_of({{0, 0}, {0.1, 3}});
  std::string how;
  GazeAlignment a;
  a.align = GazeAlign::index;
  auto s = align_gaze(g, frames_at({0, 0.1}), 10, a, "f", how);
  EXPECT_NEAR(s[1].t, 0.1 + 2 * 0.1, 1e-12);  // frame 3 = last frame (1) + 2 frames at 10 fps
}

TEST(GazeAlign, IndexRefusedWithoutAnIndexOrWhenItDecreases) {
  std::string how;
  GazeAlignment a;
  a.align = GazeAlign::index;
  std::string m = refusal([&] { align_gaze(raw_of({{0, -1}}, ""), frames_at({0}), 10, a, "4C.csv", how); });
  EXPECT_TRUE(contains(m, "this format has no frame index column (use --align time)")) << m;
  m = refusal([&] { align_gaze(raw_of({{0, 4}, {1, 5}, {2, 3}}), frames_at({0}), 10, a, "g.csv", how); });
  EXPECT_TRUE(
      contains(m, "g.csv:4: world_index: expected an index >= 5 (--align index needs a non-decreasing index), found 3"))
      << m;
}

TEST(GazeOverlap, SpanFractionAndFramesCovered) {
  // Frames at 0, 1, 2, 3 s; valid samples at 0.9 and 2.7 s, an invalid one at 1.9 s.
  std::vector<GazeSample> g = {{0.9, 0.5f, 0.5f, true}, {1.9, NAN, NAN, false}, {2.7, 0.5f, 0.5f, true}};
  TimeOverlap o = time_overlap(g, frames_at({0, 1, 2, 3}), 0.5);
  EXPECT_DOUBLE_EQ(o.overlap_s, 2.7 - 0.9);
  EXPECT_DOUBLE_EQ(o.drive_fraction, (2.7 - 0.9) / 3);
  EXPECT_EQ(o.frames_covered,
            2);  // frame 1 (0.9 in [0.5,1]) and frame 3 (2.7 in [2.5,3]); frame 2 has only the invalid one
  EXPECT_EQ(o.frame_count, 4);
  o = time_overlap({{10, 0.5f, 0.5f, true}}, frames_at({0, 1}), 0.5);
  EXPECT_EQ(o.overlap_s, 0);
  EXPECT_EQ(o.frames_covered, 0);
}

// ---------------------------------------------------------------- the edit of a drive

fs::path no_gaze_drive(const TempDir& tmp, long frames = 40, double fps = 10) {
  fixture::FixtureOptions o;
  o.gaze = false;
  o.frames = frames;
  o.fps = fps;
  o.kind = FrameKind::none;
  return fixture::write_fixture_drive(tmp / "d", o);
}

GazeImportOptions pupil_onto(const fs::path& drive) {
  GazeImportOptions o;
  o.format = GazeFormat::pupil;
  o.file = fixture_path("pupil_new.csv");
  o.drive = drive;
  return o;
}

TEST(GazeImport, WritesGazeCsvAndKeepsTheOtherMetadata) {
  TempDir tmp;
  fs::path d = no_gaze_drive(tmp);
  replace_in_file(d / "drive.json", "\"source\"",
                  "\"weather\": \"rain\",\n  \"source\"");  // a key gazedrop does not know
  const std::string frames_before = read_text(d / "frames.csv");
  Problems p0;
  const DriveMeta before = Drive::open(d, p0).meta();
  GazeImportOptions o = pupil_onto(d);
  o.synthetic = true;
  ImportReport rep = import_gaze(o);
  EXPECT_EQ(rep.written, 10);
  EXPECT_EQ(rep.valid, 6);
  EXPECT_EQ(rep.pairing, "synthetic");
  ASSERT_TRUE(rep.overlap);
  EXPECT_EQ(rep.overlap->frames_covered, 6);  // samples at 0..0.036 s; frames 0..0.5 s have them in their 0.5 s window
  EXPECT_NEAR(rep.rate_hz, 250, 1e-6);
  EXPECT_NEAR(rep.drive_rate_hz, 250, 1e-6);
  EXPECT_FALSE(rep.notes.empty());  // covers only a little of the drive: said so

  Problems p;
  Drive drive = Drive::open(d, p);
  EXPECT_EQ(p.warning_count(), 0u) << p.str();
  ASSERT_EQ(drive.gaze().size(), 10u);
  EXPECT_DOUBLE_EQ(drive.gaze()[0].t, 0.0);
  EXPECT_NEAR(drive.gaze()[9].t, 0.036, 1e-12);
  EXPECT_FLOAT_EQ(drive.gaze()[0].y, 0.75f);
  EXPECT_FALSE(drive.gaze()[2].valid);
  const DriveMeta& m = drive.meta();
  ASSERT_TRUE(m.gaze);
  EXPECT_EQ(m.gaze->pairing, "synthetic");
  EXPECT_EQ(m.gaze->device, "Pupil Labs (Pupil Player export)");
  EXPECT_NEAR(m.gaze->rate_hz, 250, 1e-6);
  EXPECT_EQ(m.name, before.name);
  EXPECT_EQ(m.track, before.track);
  EXPECT_EQ(m.fps, before.fps);
  EXPECT_EQ(m.frame_count, before.frame_count);
  EXPECT_EQ(m.source, before.source);
  EXPECT_EQ(m.extra["weather"], "rain");
  EXPECT_EQ(m.extra["gaze_import"]["format"], "pupil");
  EXPECT_EQ(m.extra["gaze_import"]["t_gaze_first"], 100.0);
  EXPECT_EQ(read_text(d / "frames.csv"), frames_before);
  EXPECT_FALSE(fs::exists(d / "gaze.csv.tmp"));
}

TEST(GazeImport, RecordedPairingByDefaultAndForceReplaces) {
  TempDir tmp;
  fs::path d = no_gaze_drive(tmp);
  import_gaze(pupil_onto(d));
  Problems p;
  EXPECT_EQ(Drive::open(d, p).meta().gaze->pairing, "recorded");
  // A second import is refused (the drive has gaze now) unless --force.
  GazeImportOptions o = pupil_onto(d);
  o.format = GazeFormat::dreyeve;
  o.file = fixture_path("dreyeve_etg.txt");
  std::string m = refusal([&] { import_gaze(o); });
  EXPECT_TRUE(contains(m, "gaze.csv: the drive has gaze already (10 samples); use --force to replace them")) << m;
  o.force = true;
  ImportReport rep = import_gaze(o);
  EXPECT_EQ(rep.written, 10);
  Problems p2;
  Drive drive = Drive::open(d, p2);
  EXPECT_EQ(drive.gaze().size(), 10u);
  EXPECT_EQ(drive.meta().gaze->device, "SMI ETG glasses (DR(eye)VE)");
  EXPECT_NEAR(drive.gaze()[1].t, 1.0 / 60, 1e-12);
}

TEST(GazeImport, RefusedWhileTheDriveIsLockedAndLeavesItUnchanged) {
  TempDir tmp;
  fs::path d = no_gaze_drive(tmp);
  const std::string json_before = read_text(d / "drive.json");
  DriveLock held = DriveLock::acquire(d);  // as the TUI would hold it
  std::string m = refusal([&] { import_gaze(pupil_onto(d)); });
  EXPECT_TRUE(contains(m, "being edited by another gazedrop")) << m;
  EXPECT_FALSE(fs::exists(d / "gaze.csv"));
  EXPECT_EQ(read_text(d / "drive.json"), json_before);
  held.release();
  EXPECT_NO_THROW(import_gaze(pupil_onto(d)));
}

TEST(GazeImport, RefusalsLeaveTheDriveAsItWas) {
  TempDir tmp;
  fs::path d = no_gaze_drive(tmp);
  const std::string json_before = read_text(d / "drive.json");
  auto unchanged = [&] {
    EXPECT_FALSE(fs::exists(d / "gaze.csv"));
    EXPECT_EQ(read_text(d / "drive.json"), json_before);
  };
  GazeImportOptions o = pupil_onto(d);
  o.file = fixture_path("tobii_sdk.csv");  // another format
  std::string m = refusal([&] { import_gaze(o); });
  EXPECT_TRUE(contains(m, "--format tobii")) << m;
  unchanged();
  o = pupil_onto(d);
  o.alignment.offset_s = 100;  // all gaze after the drive's 3.9 s
  m = refusal([&] { import_gaze(o); });
  EXPECT_TRUE(contains(m, "expected gaze during the drive, found none: the samples span 100.000 s .. 100.036 s")) << m;
  EXPECT_TRUE(contains(m, "check --offset, --rate and --align")) << m;
  unchanged();
  o = pupil_onto(d);
  o.format = GazeFormat::tobii;
  o.file = fixture_path("tobii_sdk.csv");
  o.alignment.align = GazeAlign::index;
  m = refusal([&] { import_gaze(o); });
  EXPECT_TRUE(contains(m, "no frame index column")) << m;
  unchanged();
  o = pupil_onto(tmp / "nowhere");
  m = refusal([&] { import_gaze(o); });
  EXPECT_TRUE(contains(m, "expected an existing drive folder")) << m;
  EXPECT_FALSE(fs::exists(tmp / "nowhere"));
}

TEST(GazeImport, IndexAlignmentPutsWorldFramesOnDriveFrames) {
  TempDir tmp;
  fs::path d = no_gaze_drive(tmp);
  GazeImportOptions o = pupil_onto(d);
  o.alignment.align = GazeAlign::index;
  ImportReport rep = import_gaze(o);
  Problems p;
  Drive drive = Drive::open(d, p);
  const auto& g = drive.gaze();
  ASSERT_EQ(g.size(), 10u);
  // world_index 10,10,10 -> frame 0 (t 0, 0.1/3, 0.2/3); 11 x3 -> frame 1; 12 x2 -> frame 2; 13 x2 -> frame 3.
  EXPECT_NEAR(g[0].t, 0.0, 1e-12);
  EXPECT_NEAR(g[1].t, 0.1 / 3, 1e-12);
  EXPECT_NEAR(g[3].t, 0.1, 1e-12);
  EXPECT_NEAR(g[6].t, 0.2, 1e-12);
  EXPECT_NEAR(g[7].t, 0.25, 1e-12);
  EXPECT_NEAR(g[9].t, 0.35, 1e-12);
  EXPECT_EQ(drive.meta().extra["gaze_import"]["align"], "index");
}

}  // namespace
