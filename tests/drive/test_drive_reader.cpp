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

// Bad frames (docs/drive-format.md, "Bad frames"): refused by default; with BadFrames::keep each is
// a placeholder in its own row's place, so the later frames keep their numbers.
TEST_F(DriveReaderTest, BadFramesAreRefusedOrKeptAsPlaceholdersInTheirRows) {
  const std::string csv = test::read_text(dir / "frames.csv");
  Problems original_p;
  const Drive original = Drive::open(dir, original_p);
  // Line n of frames.csv with field k replaced.
  auto with_field = [&](int n, std::size_t k, const std::string& value) {
    std::vector<std::string> lines;
    std::string line;
    for (std::size_t i = 0, at = 0; i < csv.size(); ++i)
      if (csv[i] == '\n') {
        lines.push_back(csv.substr(at, i - at));
        at = i + 1;
      }
    std::vector<std::string> fields;
    std::string f;
    for (char ch : lines[static_cast<std::size_t>(n - 1)] + ",")
      if (ch == ',') {
        fields.push_back(f);
        f.clear();
      } else {
        f += ch;
      }
    fields[k] = value;
    for (const auto& x : fields) line += (line.empty() ? "" : ",") + x;
    return line;
  };
  set_line("frames.csv", 7, with_field(7, 2, "abc"));    // frame 5: a bad steering value
  set_line("frames.csv", 22, "20,2.0");                  // frame 20: too few fields
  set_line("frames.csv", 32, with_field(32, 1, "0.1"));  // frame 30: a time that goes back
  fs::remove(dir / "frames" / "000012.png");             // frame 12: no image
  const std::string why = refused();
  EXPECT_NE(why.find("frames.csv:7: steering: expected a finite number, found 'abc'"), std::string::npos) << why;
  EXPECT_NE(why.find("000012.png"), std::string::npos) << why;

  Problems p;
  const Drive d = Drive::open(dir, p, BadFrames::keep);
  EXPECT_FALSE(p.has_errors()) << p.str();
  EXPECT_GE(p.warning_count(), 4u);
  ASSERT_EQ(d.frame_count(), 40);
  ASSERT_EQ(d.bad_frames().size(), 4u);
  for (long f : {5L, 12L, 20L, 30L}) EXPECT_NE(d.bad_frame(f), nullptr) << f;
  EXPECT_EQ(d.bad_frame(6), nullptr);
  EXPECT_EQ(d.bad_frame(5)->str(),
            (dir / "frames.csv").string() + ":7: steering: expected a finite number, found 'abc'");
  EXPECT_EQ(d.bad_frame(20)->line, 22);
  EXPECT_NE(d.bad_frame(12)->file.find("000012.png"), std::string::npos);
  EXPECT_TRUE(d.frames()[5].placeholder);
  EXPECT_TRUE(d.frames()[20].placeholder);
  EXPECT_FALSE(d.frames()[12].placeholder);  // its row is good; its image is not
  EXPECT_FALSE(d.frames()[21].placeholder);
  // The frames after a bad row are the file's: same times and steering as before the damage.
  for (long f : {4L, 6L, 19L, 21L, 29L, 31L, 39L}) {
    EXPECT_DOUBLE_EQ(d.frames()[static_cast<std::size_t>(f)].t, original.frames()[static_cast<std::size_t>(f)].t);
    EXPECT_DOUBLE_EQ(d.frames()[static_cast<std::size_t>(f)].steering,
                     original.frames()[static_cast<std::size_t>(f)].steering);
  }
  // A lost or backwards time is put between its neighbours: times still increase, seeking works.
  for (long f = 1; f < 40; ++f)
    EXPECT_GT(d.frames()[static_cast<std::size_t>(f)].t, d.frames()[static_cast<std::size_t>(f - 1)].t) << f;
  EXPECT_EQ(d.frame_at_time(original.frames()[21].t), 21);
  EXPECT_EQ(d.frame_at_time(d.frames()[20].t), 20);
  // What concerns the whole drive still refuses it.
  test::write_text(dir / "frames.csv", csv + "40,4.0,0,10,0\n");
  Problems q;
  EXPECT_THROW(Drive::open(dir, q, BadFrames::keep), InputError);
}

}  // namespace
