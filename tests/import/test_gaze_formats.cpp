// The gaze format readers on small fixtures of their formats (tests/data/import/), with the values
// worked out by hand from the fixtures' numbers, and each bad-input case refused with file, line
// and field.
#include <cmath>

#include "tests/import/import_test_support.hpp"

using namespace gd;
using namespace gd::test;

namespace {

void expect_sample(const RawGazeSample& s, double t, bool valid, float x = NAN, float y = NAN) {
  EXPECT_NEAR(s.t, t, 1e-9) << "line " << s.line;
  EXPECT_EQ(s.valid, valid) << "line " << s.line;
  if (valid) {
    EXPECT_FLOAT_EQ(s.x, x) << "line " << s.line;
    EXPECT_FLOAT_EQ(s.y, y) << "line " << s.line;
  } else {
    EXPECT_TRUE(std::isnan(s.x) && std::isnan(s.y)) << "line " << s.line;
  }
}

// ---------------------------------------------------------------- Pupil

TEST(PupilGaze, NewNamesFlipYAndMarkLowConfidenceInvalid) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::pupil, fixture_path("pupil_new.csv"), rep);
  ASSERT_EQ(g.samples.size(), 10u);
  EXPECT_EQ(rep.rows_read, 10);
  EXPECT_EQ(rep.rejected.total(), 0);
  EXPECT_EQ(g.index_column, "world_index");
  EXPECT_EQ(g.time_column, "gaze_timestamp");
  const auto& s = g.samples;
  expect_sample(s[0], 100.000, true, 0.5f, 0.75f);  // norm_pos_y 0.25 from the bottom = 0.75 from the top
  expect_sample(s[1], 100.004, true, 0.25f, 0.25f);
  expect_sample(s[2], 100.008, false);  // confidence 0.40 < 0.6
  expect_sample(s[3], 100.012, false);  // x 1.2 outside the world frame
  expect_sample(s[4], 100.016, false);  // empty position
  expect_sample(s[5], 100.020, true, 0.75f, 1.0f);
  expect_sample(s[6], 100.024, true, 0.1f, 0.0f);
  expect_sample(s[7], 100.028, true, 0.3f, 0.4f);  // confidence exactly 0.6 is kept
  expect_sample(s[8], 100.032, false);             // nan
  expect_sample(s[9], 100.036, true, 0.4f, 0.6f);
  EXPECT_EQ(s[0].index, 10);
  EXPECT_EQ(s[9].index, 13);
  EXPECT_EQ(s[2].line, 4);
  EXPECT_EQ(rep.invalid.count("confidence below 0.6"), 1);
  EXPECT_EQ(rep.invalid.count("outside the world frame"), 1);
  EXPECT_EQ(rep.invalid.count("position NaN or empty"), 2);
  ASSERT_EQ(rep.invalid.items()[0].first_lines.size(), 1u);
  double rate = 0, median = 0;
  measure_rate(g.samples, rate, median);
  EXPECT_NEAR(rate, 9 / 0.036, 1e-6);
  EXPECT_NEAR(median, 0.004, 1e-9);
}

TEST(PupilGaze, OldNamesGiveTheSameSamples) {
  ImportReport a, b;
  RawGaze n = read_fixture(GazeFormat::pupil, fixture_path("pupil_new.csv"), a);
  RawGaze o = read_fixture(GazeFormat::pupil, fixture_path("pupil_old.csv"), b);
  ASSERT_EQ(n.samples.size(), o.samples.size());
  for (std::size_t i = 0; i < n.samples.size(); ++i) {
    EXPECT_EQ(n.samples[i].t, o.samples[i].t);
    EXPECT_EQ(n.samples[i].index, o.samples[i].index);
    EXPECT_EQ(n.samples[i].valid, o.samples[i].valid);
    if (n.samples[i].valid) {
      EXPECT_EQ(n.samples[i].y, o.samples[i].y);
    }
  }
  EXPECT_EQ(o.index_column, "index");
  EXPECT_TRUE(contains(b.conversions[0], "old Pupil column names"));
}

TEST(PupilGaze, MinConfidenceIsASetting) {
  ImportReport rep;
  GazeReadOptions opt;
  opt.min_confidence = 0.95;
  RawGaze g = read_fixture(GazeFormat::pupil, fixture_path("pupil_new.csv"), rep, opt);
  EXPECT_TRUE(g.samples[1].valid);   // 0.95
  EXPECT_FALSE(g.samples[5].valid);  // 0.90
  EXPECT_EQ(rep.invalid.count("confidence below 0.95"), 4);
}

TEST(PupilGaze, TruncatedLastRowIsSkippedAndReported) {
  TempDir tmp;
  std::string text = fixture_text("pupil_new.csv");
  text = text.substr(0, text.rfind("100.036,")) + "100.036,13,0.99,0.4";  // cut into the last row
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::pupil, write_variant(tmp, "g.csv", text), rep);
  EXPECT_EQ(g.samples.size(), 9u);
  EXPECT_EQ(rep.rows_read, 10);
  EXPECT_EQ(rep.rejected.count("truncated last row"), 1);
  EXPECT_EQ(rep.rejected.items()[0].first_lines, std::vector<long>{11});
}

TEST(PupilGaze, BadInputIsRefusedWithFileLineAndField) {
  TempDir tmp;
  const std::string good = fixture_text("pupil_new.csv");
  auto refuse = [&](const std::string& text) {
    std::string path = write_variant(tmp, "gaze_positions.csv", text);
    return refusal([&] {
      ImportReport r;
      check_gaze_times(read_fixture(GazeFormat::pupil, path, r), path);
    });
  };
  // wrong separator
  std::string m = refuse(replace_all(good, ",", ";"));
  EXPECT_TRUE(contains(m, "gaze_positions.csv:1: header: expected a header with gaze_timestamp")) << m;
  EXPECT_TRUE(contains(m, "separated by ';', not ','")) << m;
  // missing column
  m = refuse(replace_all(good, "norm_pos_y", "norm_pos_z"));
  EXPECT_TRUE(contains(m, "(missing: norm_pos_y)")) << m;
  // NaN time
  m = refuse(replace_all(good, "100.012,", "nan,"));
  EXPECT_TRUE(contains(m, "gaze_positions.csv:5: gaze_timestamp: expected a finite time in s, found 'nan'")) << m;
  // out-of-range confidence
  m = refuse(replace_all(good, "100.016,11,0.99", "100.016,11,1.7"));
  EXPECT_TRUE(contains(m, ":6: confidence: expected a confidence in [0,1], found '1.7'")) << m;
  // garbage in a position
  m = refuse(replace_all(good, "0.75,0.0,", "0.75,zero,"));
  EXPECT_TRUE(contains(m, ":7: norm_pos_y: expected a number (or empty or NaN when lost), found 'zero'")) << m;
  // empty file, and a header only
  m = refuse("");
  EXPECT_TRUE(contains(m, "found an empty file")) << m;
  m = refuse(good.substr(0, good.find('\n') + 1));
  EXPECT_TRUE(contains(m, "expected gaze samples, found none")) << m;
  // a Tobii file given as Pupil
  m = refuse(fixture_text("tobii_sdk.csv"));
  EXPECT_TRUE(contains(m, "this looks like a Tobii Pro SDK CSV (--format tobii)")) << m;
  // a short row in the middle is an error, not a truncation
  m = refuse(replace_all(good, "100.020,11,0.90,0.75,0.0,100.020-0,1.5", "100.020,11"));
  EXPECT_TRUE(contains(m, ":7: expected at least 5 fields, found 2")) << m;
}

TEST(PupilGaze, DecreasingTimeIsRefusedByTheSharedCheck) {
  TempDir tmp;
  std::string path = write_variant(tmp, "g.csv", replace_all(fixture_text("pupil_new.csv"), "100.020,", "100.001,"));
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::pupil, path, rep);
  std::string m = refusal([&] { check_gaze_times(g, path); });
  EXPECT_TRUE(contains(
      m, "g.csv:7: gaze_timestamp: expected a time >= 100.016 s (line 6; times must not decrease), found 100.001 s"))
      << m;
}

// ---------------------------------------------------------------- Tobii Pro SDK CSV

void check_tobii_sdk(const RawGaze& g, const ImportReport& rep) {
  ASSERT_EQ(g.samples.size(), 8u);
  EXPECT_EQ(rep.rows_read, 9);
  EXPECT_EQ(rep.rejected.count("truncated last row"), 1);
  EXPECT_EQ(rep.rejected.items()[0].first_lines, std::vector<long>{10});
  const auto& s = g.samples;
  expect_sample(s[0], 1.000000, true, 0.3f, 0.5f);  // both eyes averaged
  expect_sample(s[1], 1.011111, true, 0.3f, 0.5f);
  expect_sample(s[2], 1.022222, true, 0.3f, 0.3f);  // left only
  expect_sample(s[3], 1.033333, true, 0.7f, 0.1f);  // right only
  expect_sample(s[4], 1.044444, false);             // neither
  expect_sample(s[5], 1.055555, false);             // y = 2.0: below the display
  expect_sample(s[6], 1.066666, true, 0.2f, 0.2f);
  expect_sample(s[7], 1.077777, true, 0.7f, 0.7f);
  EXPECT_EQ(rep.invalid.count("neither eye valid"), 1);
  EXPECT_EQ(rep.invalid.count("outside the display area"), 1);
}

TEST(TobiiCsvGaze, AveragesTheEyesAndSkipsATruncatedLastRow) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii, fixture_path("tobii_sdk.csv"), rep);
  check_tobii_sdk(g, rep);
  EXPECT_TRUE(g.index_column.empty());
  double rate = 0, median = 0;
  measure_rate(g.samples, rate, median);
  EXPECT_NEAR(rate, 7 / 0.077777, 1e-6);
}

TEST(TobiiCsvGaze, WindowsLineEndingsGiveTheSameSamples) {
  TempDir tmp;
  for (const char* eol : {"\r\n", "\r\r\n"}) {
    ImportReport rep;
    std::string path = write_variant(tmp, "4C.csv", replace_all(fixture_text("tobii_sdk.csv"), "\n", eol));
    RawGaze g = read_fixture(GazeFormat::tobii, path, rep);
    SCOPED_TRACE(eol[1] == '\r' ? "\\r\\r\\n" : "\\r\\n");
    check_tobii_sdk(g, rep);
  }
}

TEST(TobiiCsvGaze, AFixationFileIsReadWithEachFixationOverItsDuration) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii, fixture_path("tobii_fixations_emdat.csv"), rep);
  EXPECT_EQ(g.device, "Tobii (fixation file)");
  EXPECT_EQ(rep.rejected.count("a saccade (not a gaze position)"), 1);
  // 1.05 .. 1.15 s: 6 samples 20 ms apart at (0.5, 0.25); the one at 150% is invalid, once; the
  // zero-length one is a single sample.
  ASSERT_EQ(g.samples.size(), 6u + 1u + 1u);
  for (int k = 0; k < 6; ++k) expect_sample(g.samples[static_cast<std::size_t>(k)], 1.05 + 0.02 * k, true, 0.5f, 0.25f);
  expect_sample(g.samples[6], 1.15, false);
  EXPECT_EQ(rep.invalid.count("outside the display area"), 1);
  expect_sample(g.samples[7], 1.2, true, 0.2f, 0.8f);
  TempDir tmp;
  const std::string bad = write_variant(
      tmp, "f.csv", replace_all(fixture_text("tobii_fixations_emdat.csv"), "fixation,20.0", "blink,20.0"));
  std::string m = refusal([&] {
    ImportReport r;
    read_fixture(GazeFormat::tobii, bad, r);
  });
  EXPECT_TRUE(contains(m, "f.csv:5: label: expected fixation or saccade, found 'blink'")) << m;
}

TEST(TobiiCsvGaze, BadInputIsRefused) {
  TempDir tmp;
  const std::string good = fixture_text("tobii_sdk.csv");
  auto refuse = [&](const std::string& text) {
    std::string path = write_variant(tmp, "4C.csv", text);
    return refusal([&] {
      ImportReport r;
      read_fixture(GazeFormat::tobii, path, r);
    });
  };
  std::string m = refuse(replace_all(good, "device_time_stamp", "time"));
  EXPECT_TRUE(contains(m, "missing: device_time_stamp (system_time_stamp is too coarse to time the samples)")) << m;
  m = refuse(replace_all(good, ";", "\t"));
  EXPECT_TRUE(contains(m, "separated by tab, not ';'")) << m;
  m = refuse(replace_all(good, "0;1044444", "7;1044444"));
  EXPECT_TRUE(contains(m, "4C.csv:6: right_gaze_point_validity: expected 1 or 0, found '7'")) << m;
  m = refuse(replace_all(good, "(0.3, 0.3);1.00000000002e+15", "0.3 0.3;1.00000000002e+15"));
  EXPECT_TRUE(
      contains(m, "4C.csv:4: left_gaze_point_on_display_area: expected a point like '(0.5, 0.5)', found '0.3 0.3'"))
      << m;
  m = refuse(replace_all(good, "0;1022222;", "0;nan;"));
  EXPECT_TRUE(contains(m, "4C.csv:4: device_time_stamp: expected an integer time in us, found 'nan'")) << m;
  m = refuse(fixture_text("pupil_new.csv"));
  EXPECT_TRUE(contains(m, "this looks like a Pupil Player gaze_positions.csv (--format pupil)")) << m;
  m = refuse("\r\r\n");
  EXPECT_TRUE(contains(m, "found an empty file")) << m;
}

// ---------------------------------------------------------------- Tobii Studio / Pro Lab TSV

TEST(TobiiTsvGaze, StudioExportWithMetadataBlockAndDecimalCommas) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, fixture_path("tobii_studio.tsv"), rep);
  EXPECT_EQ(rep.rows_read, 9);
  EXPECT_EQ(rep.rejected.count("no gaze data in the row (an event or a gap)"), 1);
  ASSERT_EQ(g.samples.size(), 8u);
  const auto& s = g.samples;
  // Normalised by the metadata's "Recording resolution: 1280 x 1024" (the screen), not the media size.
  expect_sample(s[0], 0.000, true, 0.5f, 0.5f);
  expect_sample(s[1], 0.016, true, static_cast<float>(320.5 / 1280), static_cast<float>(256.25 / 1024));
  expect_sample(s[2], 0.033, false);  // validity 4/4
  expect_sample(s[3], 0.050, true, 1.0f, 1.0f);
  expect_sample(s[4], 0.066, false);  // 1408 px > 1280
  expect_sample(s[5], 0.100, false);  // validity 2/3
  expect_sample(s[6], 0.116, true, 0.0f, 0.0f);
  expect_sample(s[7], 0.133, false);  // -1: not found
  EXPECT_EQ(s[0].line, 13);
  // Named by the better eye's code: 4/4 not found, 2/3 uncertain.
  EXPECT_EQ(rep.invalid.count("validity 4 on both eyes (not found)"), 1);
  EXPECT_EQ(rep.invalid.count("validity 2 on both eyes (uncertain)"), 1);
  EXPECT_EQ(rep.invalid.count("outside the screen"), 1);
  EXPECT_EQ(rep.invalid.count("no gaze point (-1)"), 1);
  EXPECT_EQ(g.device, "Tobii (Studio TSV)");
  std::string all;
  for (const auto& c : rep.conversions) all += c + "\n";
  EXPECT_TRUE(contains(all, "skipped a metadata block of 11 lines before the header (line 12)")) << all;
  EXPECT_TRUE(contains(all, "decimal commas read as decimal points")) << all;
  EXPECT_TRUE(contains(all, "pixels / 1280x1024 (the export's screen size)")) << all;
}

TEST(TobiiTsvGaze, FrameSizeOverridesTheExportsSizes) {
  ImportReport rep;
  GazeReadOptions opt;
  opt.frame_size = FrameSize{2560, 2048};
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, fixture_path("tobii_studio.tsv"), rep, opt);
  expect_sample(g.samples[0], 0.0, true, 0.25f, 0.25f);
  expect_sample(g.samples[4], 0.066, true, 0.55f, 0.25f);  // inside the larger screen
}

TEST(TobiiTsvGaze, ProLabExportSkipsOtherSensorsAndReadsValidWords) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, fixture_path("tobii_prolab.tsv"), rep);
  EXPECT_EQ(rep.rows_read, 7);
  EXPECT_EQ(rep.rejected.count("not an eye-tracker row (Sensor 'Mouse')"), 1);
  EXPECT_EQ(rep.rejected.count("no gaze data in the row (an event or a gap)"), 1);
  ASSERT_EQ(g.samples.size(), 5u);
  expect_sample(g.samples[0], 0.0, true, 0.5f, 0.5f);  // by Recording resolution 1920x1080; time in us
  expect_sample(g.samples[1], 0.008333, true, 0.25f, 0.25f);
  expect_sample(g.samples[2], 0.016667, false);  // both Invalid
  expect_sample(g.samples[3], 0.025, true, 1.0f, 1.0f);
  expect_sample(g.samples[4], 0.033333, false);  // outside
  EXPECT_EQ(g.device, "Tobii (Pro Lab TSV)");
  EXPECT_EQ(rep.invalid.count("both eyes Invalid"), 1);
}

TEST(TobiiTsvGaze, ProLabUnitsInBrackets) {
  TempDir tmp;
  std::string text = fixture_text("tobii_prolab.tsv");
  text = replace_all(text, "Gaze point X\t", "Gaze point X [DACS px]\t");
  text = replace_all(text, "Gaze point Y\t", "Gaze point Y [DACS px]\t");
  std::string us = replace_all(text, "Recording timestamp\t", "Recording timestamp [\xce\xbcs]\t");
  ImportReport a;
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, write_variant(tmp, "us.tsv", us), a);
  expect_sample(g.samples[1], 0.008333, true, 0.25f, 0.25f);
  std::string ms = replace_all(text, "Recording timestamp\t", "Recording timestamp [ms]\t");
  ImportReport b;
  g = read_fixture(GazeFormat::tobii_tsv, write_variant(tmp, "ms.tsv", ms), b);
  expect_sample(g.samples[1], 8.333, true, 0.25f, 0.25f);
}

TEST(TobiiTsvGaze, FixationExportByMediaSize) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, fixture_path("tobii_fixations.tsv"), rep);
  // Each fixation covers its GazeEventDuration, a sample every 20 ms or less, its end included:
  // 200 ms -> 11 samples 0..0.2 s; 150 ms -> 9 (steps of 18.75 ms) 0.2..0.35 s; 100 ms -> 6 at 0.65..0.75 s.
  ASSERT_EQ(g.samples.size(), 11u + 9u + 6u);
  EXPECT_EQ(rep.rejected.count("no gaze data in the row (an event or a gap)"), 1);
  for (int k = 0; k <= 10; ++k) expect_sample(g.samples[static_cast<std::size_t>(k)], 0.02 * k, true, 0.5f, 0.5f);
  expect_sample(g.samples[11], 0.2, true, 0.25f, 0.25f);
  expect_sample(g.samples[12], 0.21875, true, 0.25f, 0.25f);
  expect_sample(g.samples[19], 0.35, true, 0.25f, 0.25f);
  expect_sample(g.samples[20], 0.65, true, 1.0f, 0.0f);
  expect_sample(g.samples[25], 0.75, true, 1.0f, 0.0f);
  for (std::size_t i = 0; i < g.samples.size(); ++i) EXPECT_EQ(g.samples[i].line, i < 11 ? 2 : i < 20 ? 3 : 5) << i;
  std::string all;
  for (const auto& c : rep.conversions) all += c + "\n";
  EXPECT_TRUE(contains(all, "each fixation at its mapped point over its GazeEventDuration")) << all;
}

TEST(TobiiTsvGaze, BadInputIsRefused) {
  TempDir tmp;
  auto refuse = [&](const std::string& text, GazeReadOptions o = {}) {
    std::string path = write_variant(tmp, "export.tsv", text);
    return refusal([&] {
      ImportReport r;
      read_fixture(GazeFormat::tobii_tsv, path, r, o);
    });
  };
  const std::string studio = fixture_text("tobii_studio.tsv");
  // no size anywhere: the metadata line and the media columns removed
  std::string no_size = replace_all(studio, "Recording resolution: 1280 x 1024\n", "");
  no_size = replace_all(no_size, "MediaWidth", "W");
  std::string m = refuse(no_size);
  EXPECT_TRUE(contains(m, "export.tsv:11: GazePointX (ADCSpx): expected the size that normalises these pixels")) << m;
  EXPECT_TRUE(contains(m, "--frame-size WxH")) << m;
  GazeReadOptions with_size;
  with_size.frame_size = FrameSize{1280, 1024};
  ImportReport ok;
  EXPECT_EQ(read_fixture(GazeFormat::tobii_tsv, write_variant(tmp, "sized.tsv", no_size), ok, with_size).samples.size(),
            8u);
  // a validity code out of range
  m = refuse(replace_all(studio, "100\t6\t960\t768\t2\t3", "100\t6\t960\t768\t2\t9"));
  EXPECT_TRUE(contains(m, "export.tsv:19: ValidityRight: expected a validity code 0..4, found '9'")) << m;
  // garbage in a coordinate, NaN time
  m = refuse(replace_all(studio, "1408\t512", "14x8\t512"));
  EXPECT_TRUE(contains(m, "export.tsv:17: GazePointX (ADCSpx): expected a number")) << m;
  m = refuse(replace_all(studio, "\n116\t7", "\nNaN\t7"));
  EXPECT_TRUE(contains(m, "export.tsv:20: RecordingTimestamp: expected a finite time, found 'NaN'")) << m;
  // comma-separated instead of tabs; and the wrong format
  m = refuse(replace_all(fixture_text("tobii_prolab.tsv"), "\t", ","));
  EXPECT_TRUE(contains(m, "separated by ','")) << m;
  m = refuse(fixture_text("dreyeve_etg.txt"));
  EXPECT_TRUE(contains(m, "this looks like a DR(eye)VE etg_samples.txt (--format dreyeve)")) << m;
  m = refuse("");
  EXPECT_TRUE(contains(m, "found an empty file")) << m;
  m = refuse(replace_all(fixture_text("tobii_prolab.tsv"), "Gaze point", "Gaze pt"));
  EXPECT_TRUE(contains(m, "missing: GazePointX/Y (ADCSpx), Gaze point X/Y [DACS px] or MappedFixationPointX/Y")) << m;
}

TEST(TobiiTsvGaze, DecreasingTimeIsRefused) {
  TempDir tmp;
  std::string path =
      write_variant(tmp, "e.tsv", replace_all(fixture_text("tobii_prolab.tsv"), "\n25000\t", "\n5000\t"));
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::tobii_tsv, path, rep);
  std::string m = refusal([&] { check_gaze_times(g, path); });
  EXPECT_TRUE(contains(m, "e.tsv:7: Recording timestamp: expected a time >= 0.016667 s")) << m;
}

// ---------------------------------------------------------------- DR(eye)VE

TEST(DreyeveGaze, TimesFromGlassesFramesAndBlinksInvalid) {
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::dreyeve, fixture_path("dreyeve_etg.txt"), rep);
  ASSERT_EQ(g.samples.size(), 10u);
  EXPECT_EQ(rep.rows_read, 10);
  const auto& s = g.samples;
  expect_sample(s[0], 0.0, true, 0.5f, 0.5f);
  expect_sample(s[1], 1.0 / 60, true, 0.25f, 0.25f);  // the second sample of a frame: 1/60 s later
  expect_sample(s[2], 1.0 / 30, false);               // Blink, NaN
  expect_sample(s[3], 1.0 / 30 + 1.0 / 60, false);    // Blink with a position
  expect_sample(s[4], 2.0 / 30, false);               // X < 0
  expect_sample(s[5], 3.0 / 30, true, 1.0f, 1.0f);    // a frame's only sample; the frame's far corner
  expect_sample(s[6], 4.0 / 30, true, 0.1f, 0.1f);    // three samples spread over the frame
  expect_sample(s[7], 4.0 / 30 + 1.0 / 90, true, 0.2f, 0.2f);
  expect_sample(s[8], 4.0 / 30 + 2.0 / 90, true, 0.3f, 0.3f);
  expect_sample(s[9], 5.0 / 30, false);  // NaN without a blink
  EXPECT_EQ(rep.invalid.count("blink"), 2);
  EXPECT_EQ(rep.invalid.count("outside the glasses' video frame"), 1);
  EXPECT_EQ(rep.invalid.count("position NaN (tracking lost)"), 1);
  EXPECT_EQ(g.index_column, "frame_gar");
  EXPECT_EQ(s[5].index, 2);
  EXPECT_EQ(s[9].index, 4);
}

TEST(DreyeveGaze, WithoutHeaderTabsAndAnotherFrameSize) {
  TempDir tmp;
  std::string text = fixture_text("dreyeve_etg.txt");
  text = text.substr(text.find('\n') + 1);
  text = replace_all(text, " ", "\t");
  GazeReadOptions o;
  o.frame_size = FrameSize{1920, 1440};
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::dreyeve, write_variant(tmp, "etg.txt", text), rep, o);
  ASSERT_EQ(g.samples.size(), 10u);
  expect_sample(g.samples[0], 0.0, true, 0.25f, 0.25f);
  EXPECT_EQ(g.samples[0].line, 1);
}

TEST(DreyeveGaze, BadInputIsRefused) {
  TempDir tmp;
  const std::string good = fixture_text("dreyeve_etg.txt");
  auto refuse = [&](const std::string& text) {
    std::string path = write_variant(tmp, "etg_samples.txt", text);
    return refusal([&] {
      ImportReport r;
      RawGaze g = read_fixture(GazeFormat::dreyeve, path, r);
      check_gaze_times(g, path);
    });
  };
  std::string m = refuse(replace_all(good, " ", ","));
  EXPECT_TRUE(contains(m, "etg_samples.txt:1: header:")) << m;
  EXPECT_TRUE(contains(m, "separated by ','")) << m;
  m = refuse(replace_all(good.substr(good.find('\n') + 1), " ", ";"));
  EXPECT_TRUE(contains(m, "etg_samples.txt:1: expected space-separated rows")) << m;
  EXPECT_TRUE(contains(m, "(the fields seem separated by ';')")) << m;
  m = refuse(replace_all(good, "3 2 960.00", "1 2 960.00"));  // frame_etg goes back: time decreases
  EXPECT_TRUE(contains(m, "etg_samples.txt:7: frame_etg: expected a time >= ")) << m;
  m = refuse(replace_all(good, "4 3 192.00", "x 3 192.00"));
  EXPECT_TRUE(contains(m, "etg_samples.txt:9: frame_etg: expected a frame number >= 0, found 'x'")) << m;
  m = refuse(replace_all(good, "288.00 216.00", "288.00 abc"));
  EXPECT_TRUE(contains(m, "etg_samples.txt:10: Y: expected a number of pixels or NaN, found 'abc'")) << m;
  m = refuse("");
  EXPECT_TRUE(contains(m, "found an empty file")) << m;
  m = refuse(fixture_text("pupil_old.csv"));
  EXPECT_TRUE(contains(m, "this looks like a Pupil Player gaze_positions.csv")) << m;
}

TEST(DreyeveGaze, TruncatedLastRowIsSkipped) {
  TempDir tmp;
  std::string text = fixture_text("dreyeve_etg.txt");
  text = text.substr(0, text.rfind("5 4 480.00")) + "5 4 480.00";  // cut into the last row
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::dreyeve, write_variant(tmp, "etg.txt", text), rep);
  EXPECT_EQ(g.samples.size(), 9u);
  EXPECT_EQ(rep.rejected.count("truncated last row"), 1);
}

// ---------------------------------------------------------------- DATAD

TEST(DatadGaze, ScreenPixelsByFrameSizeAndUnixTime) {
  ImportReport rep;
  GazeReadOptions o;
  o.frame_size = FrameSize{5760, 1010};
  RawGaze g = read_fixture(GazeFormat::datad, fixture_path("datad_feature.csv"), rep, o);
  ASSERT_EQ(g.samples.size(), 5u);
  expect_sample(g.samples[0], 1721721816.442, true, 0.5f, 0.5f);
  expect_sample(g.samples[1], 1721721816.456, true, 1.0f, 1.0f);
  expect_sample(g.samples[2], 1721721816.470, false);
  expect_sample(g.samples[3], 1721721816.484, false);
  expect_sample(g.samples[4], 1721721816.498, true, 0.25f, 0.25f);
  EXPECT_EQ(rep.invalid.count("outside the screen"), 1);
}

TEST(DatadGaze, NeedsTheScreenSizeAndItsColumns) {
  TempDir tmp;
  std::string m = refusal([&] {
    ImportReport r;
    read_fixture(GazeFormat::datad, fixture_path("datad_feature.csv"), r);
  });
  EXPECT_TRUE(contains(m, "--frame-size: expected the surround screen's size in pixels")) << m;
  EXPECT_TRUE(contains(m, "e.g. --frame-size 5760x1010")) << "the size docs/importers.md gives:\n" << m;
  GazeReadOptions o;
  o.frame_size = FrameSize{5760, 1010};
  std::string path =
      write_variant(tmp, "f.csv", replace_all(fixture_text("datad_feature.csv"), "ScreenPoint2D_y", "y"));
  m = refusal([&] {
    ImportReport r;
    read_fixture(GazeFormat::datad, path, r, o);
  });
  EXPECT_TRUE(contains(m, "(missing: ScreenPoint2D_y)")) << m;
}

// ---------------------------------------------------------------- shared text helpers

TEST(ImportText, BinaryFilesAndEncodings) {
  TempDir tmp;
  auto refuse = [&](GazeFormat f, const std::string& text) {
    std::string path = write_variant(tmp, "in", text);
    return refusal([&] {
      ImportReport r;
      read_fixture(f, path, r);
    });
  };
  const std::string png("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16);
  std::string m = refuse(GazeFormat::pupil, png);
  EXPECT_TRUE(contains(m,
                       "in: expected a header with gaze_timestamp (or timestamp), world_index (or index), confidence, "
                       "norm_pos_x, norm_pos_y, found a PNG image, not a text file"))
      << m;
  m = refuse(GazeFormat::dreyeve, png);
  EXPECT_TRUE(contains(m, "found a PNG image, not a text file")) << m;
  m = refuse(GazeFormat::tobii_tsv, std::string("\xff\xfeR\0e\0c\0", 8));
  EXPECT_TRUE(contains(m, "found UTF-16 text, not a text file in UTF-8 (export or save it as UTF-8)")) << m;
  // A UTF-8 byte-order mark is fine.
  ImportReport rep;
  RawGaze g = read_fixture(GazeFormat::pupil,
                           write_variant(tmp, "bom.csv", "\xef\xbb\xbf" + fixture_text("pupil_new.csv")), rep);
  EXPECT_EQ(g.samples.size(), 10u);
}

TEST(ImportText, FrameSizesNumbersAndColumnNames) {
  ASSERT_TRUE(parse_frame_size("960x720"));
  EXPECT_EQ(parse_frame_size("1280 x 1024")->height, 1024);
  EXPECT_FALSE(parse_frame_size("960"));
  EXPECT_FALSE(parse_frame_size("0x720"));
  EXPECT_FALSE(parse_frame_size("-5x3"));
  bool comma = false;
  EXPECT_EQ(*parse_number("0,5", &comma), 0.5);
  EXPECT_TRUE(comma);
  EXPECT_FALSE(parse_number("1,234.5"));
  EXPECT_FALSE(parse_number("1,2,3"));
  auto c = split_column_name("Gaze point X [DACS px]");
  EXPECT_EQ(c.base, "gaze point x");
  EXPECT_EQ(c.unit, "dacs px");
  c = split_column_name("GazePointX (ADCSpx)");
  EXPECT_EQ(c.base, "gazepointx");
  EXPECT_EQ(c.unit, "adcspx");
  EXPECT_EQ(split_column_name("RecordingTimestamp").unit, "");
}

}  // namespace
