// The drive reader: a good drive, and each kind of bad input reported with file, line and field.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "core/drive/drive.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

struct DriveReaderTest : ::testing::Test {
  test::TempDir tmp;
  fs::path dir = tmp / "T1_01";
  void SetUp() override { fixture::write_fixture_drive(dir); }

  // Replaces line `n` (1-based) of a file.
  void set_line(const std::string& file, int n, const std::string& text) {
    std::string s = test::read_text(dir / file), out;
    int line = 1;
    std::size_t pos = 0;
    while (pos < s.size()) {
      auto nl = s.find('\n', pos);
      std::string l = s.substr(pos, nl - pos);
      out += (line == n ? text : l) + "\n";
      pos = nl + 1;
      ++line;
    }
    test::write_text(dir / file, out);
  }
  // Opens expecting refusal; returns all problem lines joined.
  std::string refused() {
    Problems p;
    try {
      Drive::open(dir, p);
    } catch (const InputError& e) {
      return e.problems().str();
    }
    ADD_FAILURE() << "the drive was not refused";
    return "";
  }
};

TEST_F(DriveReaderTest, GoodDriveOpensWithoutProblems) {
  Problems p;
  Drive d = Drive::open(dir, p);
  EXPECT_TRUE(p.empty()) << p.str();
  EXPECT_EQ(d.frame_count(), 40);
  EXPECT_EQ(d.meta().width, 64);
  EXPECT_EQ(d.meta().track, "T1");
  EXPECT_DOUBLE_EQ(d.frames()[10].t, 1.0);
  EXPECT_TRUE(d.frames()[10].overtake_button);
  EXPECT_FALSE(d.frames()[20].overtake_button);
  EXPECT_GT(d.gaze().size(), 230u);
  auto img = d.image(3);
  EXPECT_EQ(img->cols, 64);
  EXPECT_EQ(img->rows, 32);
  EXPECT_EQ(d.frame_at_time(1.05), 10);
  EXPECT_EQ(d.frame_at_time(-1), 0);
}

TEST_F(DriveReaderTest, WrongHeader) {
  set_line("frames.csv", 1, "frame,time,steering,speed,overtake_button");
  EXPECT_NE(
      refused().find(
          "frames.csv:1: header: expected 'frame,t,steering,speed,overtake_button[,recovery]', found 'frame,time"),
      std::string::npos);
}

TEST_F(DriveReaderTest, NonNumericField) {
  set_line("frames.csv", 5, "3,0.3,abc,25,0,0");
  EXPECT_NE(refused().find("frames.csv:5: steering: expected a finite number, found 'abc'"), std::string::npos);
}

TEST_F(DriveReaderTest, NanAndInfSteering) {
  set_line("frames.csv", 5, "3,0.3,nan,25,0,0");
  set_line("frames.csv", 6, "4,0.4,inf,25,0,0");
  std::string msg = refused();
  EXPECT_NE(msg.find("frames.csv:5: steering: expected a finite number, found 'nan'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frames.csv:6: steering: expected a finite number, found 'inf'"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, NonMonotonicTime) {
  set_line("frames.csv", 7, "5,0.1,1,25,0,0");
  EXPECT_NE(refused().find("frames.csv:7: t: expected a time after 0.4 s (times increase), found '0.1'"),
            std::string::npos);
}

TEST_F(DriveReaderTest, MissingAndExtraRows) {
  set_line("frames.csv", 13, "11,1.1,1,25,1,0\n11,1.15,1,25,1,0");  // frame 11 twice
  std::string msg = refused();
  EXPECT_NE(msg.find("frames.csv:14: frame: expected 12 (frames are numbered 0..N-1 in order), found 11"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("expected 40 rows (drive.json frame_count), found 41"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, TruncatedCsvNamesTheLine) {
  std::string s = test::read_text(dir / "frames.csv");
  test::write_text(dir / "frames.csv", s.substr(0, s.size() - 9));  // cut inside the last row
  std::string msg = refused();
  EXPECT_NE(msg.find("frames.csv:41: expected 6 fields, found"), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, MissingAndExtraFrameFiles) {
  fs::remove(dir / "frames" / "000007.png");
  fs::copy_file(dir / "frames" / "000001.png", dir / "frames" / "000040.png");
  std::string msg = refused();
  EXPECT_NE(msg.find("found 1 missing: 000007.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("found 1 extra: 000040.png"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, FramesOfTheOtherKindAreRefused) {
  fs::rename(dir / "frames" / "000002.png", dir / "frames" / "000002.jpg");
  std::string msg = refused();
  EXPECT_NE(msg.find("expected only .png frames (one kind per drive), found 1 .jpg: 000002.jpg"), std::string::npos)
      << msg;
}

TEST_F(DriveReaderTest, AllProblemsAreReportedNotOnlyTheFirst) {
  set_line("frames.csv", 5, "3,0.3,abc,25,0,0");
  set_line("frames.csv", 9, "7,0.7,1,-3,0,0");
  fs::remove(dir / "frames" / "000009.png");
  std::string msg = refused();
  EXPECT_NE(msg.find(":5: steering"), std::string::npos) << msg;
  EXPECT_NE(msg.find(":9: speed: expected a speed >= 0 m/s, found '-3'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("000009.png"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, FrameOfWrongSizeIsReportedOnDecode) {
  cv::imwrite((dir / "frames" / "000004.png").string(), cv::Mat(32, 32, CV_8UC1, cv::Scalar(0)));
  Problems p;
  Drive d = Drive::open(dir, p);  // opening decodes nothing
  try {
    d.image(4);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000004.png: size: expected 64x32 (drive.json width x height), found 32x32"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(d.image(5));
}

TEST_F(DriveReaderTest, FrameClaimingAHugeSizeIsRefusedFromItsHeader) {
  // 1.3 KB that claim 20000x20000: decoding them took seconds and hundreds of MB.
  const fs::path bomb = fs::path(GAZEDROP_SOURCE_DIR) / "tests/fuzz/corpus/gaze_maps/hang-png-claims-20000x20000";
  fs::copy_file(bomb, dir / "frames" / "000004.png", fs::copy_options::overwrite_existing);
  Problems p;
  Drive d = Drive::open(dir, p);
  try {
    d.image(4);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "000004.png: size: expected 64x32 (drive.json width x height), found 20000x20000 in its header"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(DriveReaderTest, CorruptPngIsReportedOnDecodeNotACrash) {
  std::string png = test::read_text(dir / "frames" / "000006.png");
  test::write_text(dir / "frames" / "000006.png", png.substr(0, png.size() / 3));
  Problems p;
  Drive d = Drive::open(dir, p);
  try {
    d.image(6);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000006.png: cannot decode"), std::string::npos) << e.what();
  }
}

TEST_F(DriveReaderTest, GazeOutsideTheFrameIsAWarningAndInvalid) {
  set_line("gaze.csv", 3, "0.0166667,1.4,0.5,1");
  set_line("gaze.csv", 4, "0.0333333,,,0");
  Problems p;
  Drive d = Drive::open(dir, p);
  EXPECT_FALSE(p.has_errors());
  EXPECT_NE(p.str().find("gaze.csv:3: x: warning: expected a value in [0,1], found '1.4' (treated as invalid)"),
            std::string::npos)
      << p.str();
  EXPECT_FALSE(d.gaze()[1].valid);
  EXPECT_FALSE(d.gaze()[2].valid);
}

TEST_F(DriveReaderTest, GazeTimeGoingBackIsRefused) {
  set_line("gaze.csv", 10, "0.01,0.5,0.5,1");
  EXPECT_NE(refused().find("gaze.csv:10: t: expected a time >= "), std::string::npos);
}

TEST_F(DriveReaderTest, MissingDriveJson) {
  fs::remove(dir / "drive.json");
  EXPECT_NE(refused().find("drive.json: file not found"), std::string::npos);
}

TEST_F(DriveReaderTest, BrokenJsonNamesTheLine) {
  test::replace_in_file(dir / "drive.json", "\"fps\": 10.0", "\"fps\": 10,,");
  std::string msg = refused();
  EXPECT_NE(msg.find("drive.json:"), std::string::npos);
  EXPECT_NE(msg.find("expected valid JSON"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, WrongTypeInDriveJsonNamesTheField) {
  test::replace_in_file(dir / "drive.json", "\"fps\": 10.0", "\"fps\": \"ten\"");
  test::replace_in_file(dir / "drive.json", "\"gazedrop-drive/1\"", "\"gazedrop-drive/9\"");
  std::string msg = refused();
  EXPECT_NE(msg.find(": fps: expected a number > 0, found \"ten\""), std::string::npos) << msg;
  EXPECT_NE(msg.find(": format: expected 'gazedrop-drive/1', found 'gazedrop-drive/9'"), std::string::npos) << msg;
}

TEST_F(DriveReaderTest, MissingFolder) {
  dir = tmp / "nope";
  EXPECT_NE(refused().find("nope: folder not found"), std::string::npos);
}

TEST(DriveReader, DriveWithoutImagesOpens) {
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  fixture::write_fixture_drive(tmp / "d", o);
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  EXPECT_FALSE(d.has_images());
  EXPECT_FALSE(fs::exists(tmp / "d" / "frames"));
  EXPECT_THROW(d.image(0), InputError);
}

TEST(DriveReader, LargeDriveOpensWithoutDecoding) {
  // 20,000 frames without images: opening is parsing the tables, not touching images.
  test::TempDir tmp;
  fixture::FixtureOptions o;
  o.kind = FrameKind::none;
  o.frames = 20000;
  o.gaze = false;
  fixture::write_fixture_drive(tmp / "d", o);
  Problems p;
  Drive d = Drive::open(tmp / "d", p);
  EXPECT_EQ(d.frame_count(), 20000);
}

}  // namespace
