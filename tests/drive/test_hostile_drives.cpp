// Hostile drive folders (tests/data/drive/): claims that would allocate, integers that would wrap,
// deep or duplicated JSON, files that never end, numbering that overflows, model paths that leave
// the dataset. Each is refused at once with `file:line: field: expected ..., found ...`.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>

#include "core/drive/dataset.hpp"
#include "core/drive/drive.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

const fs::path data = fs::path(GAZEDROP_TESTDATA) / "drive";

struct HostileDrive : ::testing::Test {
  test::TempDir tmp;
  fs::path dir = tmp / "T1_01";
  void SetUp() override { fixture::write_fixture_drive(dir); }
  void use(const std::string& data_file, const std::string& as) {
    fs::copy_file(data / data_file, dir / as, fs::copy_options::overwrite_existing);
  }
  // The problems of a refused drive, joined; the time it took in `ms`.
  std::string refused(double* ms = nullptr) {
    Problems p;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      Drive::open(dir, p);
      ADD_FAILURE() << "the drive was not refused";
    } catch (const InputError& e) {
      if (ms) *ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return e.problems().str();
    }
    return "";
  }
};

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// 10^12 frames claimed ended in std::bad_alloc (no file, no line); 10^7 with 40 rows listed ten
// million missing frames (and 10^9 took 30 s at 1.7 GB): nothing is sized by a claim that the
// folder does not back.
TEST_F(HostileDrive, FrameCountClaimsAreCheckedBeforeAnythingIsAllocated) {
  use("frame_count_1e12.drive.json", "drive.json");
  std::string msg = refused();
  EXPECT_TRUE(has(msg, "drive.json:6: frame_count: expected an integer <= 100000000, found 1000000000000")) << msg;

  use("frame_count_1e7.drive.json", "drive.json");
  double ms = 0;
  msg = refused(&ms);
  EXPECT_TRUE(has(msg, "frames.csv: expected 10000000 rows (drive.json frame_count), found 40")) << msg;
  EXPECT_FALSE(has(msg, "missing")) << "frames/ was scanned against an unbacked claim: " << msg;
  EXPECT_LT(ms, 1000);
}

TEST_F(HostileDrive, DuplicateKeysAreRefusedWithBothLines) {
  use("frame_count_twice.drive.json", "drive.json");
  const std::string msg = refused();
  EXPECT_TRUE(has(
      msg,
      "drive.json:7: frame_count: expected each key once in an object, found 'frame_count' again (first at line 6)"))
      << msg;
}

// "width": 4294967297 became 1 (a 1x32 drive that `info` passed), 2147483648 a negative height.
TEST_F(HostileDrive, IntegersAreRangeCheckedBeforeNarrowing) {
  use("width_2p32_plus_1.drive.json", "drive.json");
  std::string msg = refused();
  EXPECT_TRUE(has(msg, "drive.json:7: width: expected an integer <= 16384, found 4294967297")) << msg;
  use("height_2p31.drive.json", "drive.json");
  msg = refused();
  EXPECT_TRUE(has(msg, "drive.json:8: height: expected an integer <= 16384, found 2147483648")) << msg;
}

// nlohmann's bare "number overflow parsing '1e400'" had no file, line or field.
TEST_F(HostileDrive, NumberOverflowNamesFileLineAndField) {
  use("frame_count_1e400.drive.json", "drive.json");
  const std::string msg = refused();
  EXPECT_TRUE(has(msg, "drive.json:6: frame_count: expected a number within the range of a double, found '1e400'"))
      << msg;
}

TEST_F(HostileDrive, DeepNestingIsRefusedWithTheLine) {
  use("deep_unknown_key.drive.json", "drive.json");
  const std::string msg = refused();
  EXPECT_TRUE(has(msg, "drive.json:12: notes.n.n")) << msg;
  EXPECT_TRUE(has(msg, "expected JSON nested at most 32 levels deep")) << msg;
}

// frames.csv index 2^63-1: `expected_frame = index + 1` overflowed (UBSan) and the next row read
// "expected -9223372036854775808".
TEST_F(HostileDrive, HugeFrameIndexGivesOneClearMessage) {
  use("index_int64_max.frames.csv", "frames.csv");
  const std::string msg = refused();
  EXPECT_TRUE(
      has(msg, "frames.csv:4: frame: expected 2 (frames are numbered 0..N-1 in order), found 9223372036854775807"))
      << msg;
  EXPECT_FALSE(has(msg, "frames.csv:5: frame")) << msg;
  EXPECT_FALSE(has(msg, "-9223372036854775808")) << msg;
}

// A repeated and a negative index each gave a second, misleading error on the row after them.
TEST_F(HostileDrive, RepeatedOrNegativeIndexIsReportedOnce) {
  use("index_repeated_and_negative.frames.csv", "frames.csv");
  const std::string msg = refused();
  EXPECT_TRUE(has(msg, "frames.csv:4: frame: expected 2 (frames are numbered 0..N-1 in order), found 1")) << msg;
  EXPECT_TRUE(has(msg, "frames.csv:6: frame: expected 4 (frames are numbered 0..N-1 in order), found -4")) << msg;
  EXPECT_FALSE(has(msg, "frames.csv:5: frame")) << msg;
  EXPECT_FALSE(has(msg, "frames.csv:7: frame")) << msg;
}

// A 6-byte gaze.csv is held inline by std::string: the header views dangled after CsvFile moved
// (ASan: stack-buffer-overflow in DriveReader::wrong_header).
TEST_F(HostileDrive, ShortCsvFileIsQuotedCorrectly) {
  use("short_header.gaze.csv", "gaze.csv");
  const std::string msg = refused();
  EXPECT_TRUE(has(msg, "gaze.csv:1: header: expected 't,x,y,valid', found 't,x,y'")) << msg;
}

// A FIFO as frames.csv blocked Drive::open forever; one named like a frame blocked its decoding.
TEST_F(HostileDrive, FifosAreRefusedWithoutBlocking) {
  fs::remove(dir / "frames.csv");
  ASSERT_EQ(::mkfifo((dir / "frames.csv").c_str(), 0644), 0);
  fs::remove(dir / "frames" / "000003.png");
  ASSERT_EQ(::mkfifo((dir / "frames" / "000003.png").c_str(), 0644), 0);
  std::string msg = refused();
  EXPECT_TRUE(has(msg, "frames.csv: expected a regular file, found a FIFO")) << msg;
  fixture::write_fixture_drive(dir);
  fs::remove(dir / "frames" / "000003.png");
  ASSERT_EQ(::mkfifo((dir / "frames" / "000003.png").c_str(), 0644), 0);
  msg = refused();
  EXPECT_TRUE(has(msg, "expected regular files, found 1 that are not (a FIFO, device or folder): 000003.png")) << msg;
  EXPECT_FALSE(has(msg, "missing")) << msg;
}

// "model": "../../../../dev/zero" passed `info` and hung `export`; the same for gaze_model.
TEST(HostileDataset, ModelPathsMustStayInsideTheDataset) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  for (const auto& [file, field, why] :
       {std::tuple<std::string, std::string, std::string>{"model_escapes.dataset.json", "model",
                                                          "a path that leaves the dataset ('../../../../dev/zero')"},
        {"gaze_model_absolute.dataset.json", "gaze_model", "an absolute path ('/dev/zero')"}}) {
    fs::copy_file(data / file, tmp / "dataset.json", fs::copy_options::overwrite_existing);
    Problems p;
    try {
      Dataset::open(tmp.path(), p);
      ADD_FAILURE() << file << " was accepted";
    } catch (const InputError& e) {
      EXPECT_TRUE(has(e.what(), "dataset.json:2: " + field +
                                    ": expected a file path relative to the dataset and inside it, found " + why))
          << e.what();
    }
  }
  // Inside is fine, also through a detour that comes back.
  test::write_text(tmp / "dataset.json", R"({"format": "gazedrop-dataset/1", "model": "models/../models/a.gdm"})");
  Problems p;
  EXPECT_EQ(*Dataset::open(tmp.path(), p).model_path(), tmp.path() / "models/../models/a.gdm");
}

}  // namespace
