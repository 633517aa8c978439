// `gazedrop info` as a user runs it: on a good drive, a dataset, a read-only copy, broken copies.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli.hpp"
#include "tests/support/temp_dir.hpp"
#include "tools/fixture_drive.hpp"

using namespace gd;
namespace fs = std::filesystem;

namespace {

using test::gazedrop;

TEST(CliInfo, SummarisesADrive) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  auto r = gazedrop("info " + test::shell_quote((tmp / "T1_01").string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames     40 png 64x32, 4.0 s at 10 fps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 overtake (10 frames)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("problems   none"), std::string::npos) << r.out;
}

// A labels.journal that is a FIFO blocked nothing and said nothing ("problems none", the button's
// segments gone, a labels.json named that does not exist): now it is an error naming the journal,
// and the segments are the overtake button's.
TEST(CliInfo, AJournalThatIsAFifoIsAProblemNamingIt) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  ASSERT_EQ(::mkfifo((tmp / "T1_01" / "labels.journal").c_str(), 0600), 0);
  auto r = gazedrop("info " + test::shell_quote((tmp / "T1_01").string()));
  EXPECT_NE(r.out.find("1 overtake (10 frames)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("labels.journal: expected the labels' journal, a regular file, found a FIFO"), std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("problems   none"), std::string::npos) << r.out;
}

TEST(CliInfo, JsonForADataset) {
  test::TempDir tmp;
  fixture::write_fixture_dataset(tmp.path());
  auto r = gazedrop("info --json " + test::shell_quote(tmp.path().string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["kind"], "dataset");
  ASSERT_EQ(j["drives"].size(), 2u);
  EXPECT_EQ(j["drives"][1]["split"], "unseen");
  EXPECT_EQ(j["drives"][0]["summary"]["frames"], 40);
  EXPECT_EQ(j["frames"], 80);
}

TEST(CliInfo, WorksOnAReadOnlyCopyAndWritesNothing) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  std::vector<std::string> before;
  for (auto& e : fs::recursive_directory_iterator(tmp / "d")) before.push_back(e.path().string());
  for (auto& e : fs::recursive_directory_iterator(tmp / "d")) ::chmod(e.path().c_str(), e.is_directory() ? 0555 : 0444);
  ::chmod((tmp / "d").c_str(), 0555);
  auto r = gazedrop("info --deep " + test::shell_quote((tmp / "d").string()));
  EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("40 frames decoded, 0 failed"), std::string::npos) << r.out;
  std::vector<std::string> after;
  for (auto& e : fs::recursive_directory_iterator(tmp / "d")) after.push_back(e.path().string());
  EXPECT_EQ(before, after);
}

TEST(CliInfo, BrokenCopiesExitOneWithFileAndLine) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  test::replace_in_file(tmp / "d" / "frames.csv", "\n3,", "\n3,x");
  auto r = gazedrop("info " + test::shell_quote((tmp / "d").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("frames.csv:5: t: expected a finite number, found 'x0.3'"), std::string::npos) << r.out;
}

TEST(CliInfo, DeepFindsACorruptFrame) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "d");
  test::write_text(tmp / "d" / "frames" / "000003.png", "not a png");
  auto shallow = gazedrop("info " + test::shell_quote((tmp / "d").string()));
  EXPECT_EQ(shallow.exit_code, 0);  // opening decodes no image
  auto r = gazedrop("info --deep " + test::shell_quote((tmp / "d").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.out.find("000003.png: cannot decode"), std::string::npos) << r.out;
}

TEST(CliInfo, UsageErrorsExitTwoAndHelpWorks) {
  EXPECT_EQ(gazedrop("info").exit_code, 2);
  EXPECT_EQ(gazedrop("info --bogus x").exit_code, 2);
  auto h = gazedrop("info --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--deep"), std::string::npos);
  EXPECT_EQ(gazedrop("info /nonexistent/x").exit_code, 1);
}

}  // namespace

namespace {

const fs::path hostile_drives = fs::path(GAZEDROP_TESTDATA) / "drive";

}  // namespace

// `info --json` died on nlohmann's "invalid UTF-8 byte" when a problem quoted a non-UTF-8 byte; the
// byte is now quoted escaped and the output is valid JSON.
TEST(CliInfo, JsonWithProblemsQuotingNonUtf8Bytes) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  fs::copy_file(hostile_drives / "steering_not_utf8.frames.csv", tmp / "T1_01" / "frames.csv",
                fs::copy_options::overwrite_existing);
  auto r = gazedrop("info --json " + test::shell_quote((tmp / "T1_01").string()));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.err.find("invalid UTF-8"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& p = j["drive"]["problems"].at(0);
  EXPECT_EQ(p["line"], 3);
  EXPECT_EQ(p["field"], "steering");
  EXPECT_EQ(p["message"], "expected a finite number, found '\\xff\\xfe'");
}

// "width": 4294967297 showed as a 1x32 drive and `info` exited 0; 1e400 printed nlohmann's bare
// message; duplicate keys were taken silently.
TEST(CliInfo, DriveJsonClaimsAreRefusedWithFileLineAndField) {
  test::TempDir tmp;
  fixture::write_fixture_drive(tmp / "T1_01");
  for (const auto& [file, part] :
       {std::pair<std::string, std::string>{"width_2p32_plus_1.drive.json",
                                            "drive.json:7: width: expected an integer <= 16384, found 4294967297"},
        {"frame_count_1e400.drive.json",
         "drive.json:6: frame_count: expected a number within the range of a double, found '1e400'"},
        {"frame_count_twice.drive.json", "drive.json:7: frame_count: expected each key once"},
        {"frame_count_1e12.drive.json", "drive.json:6: frame_count: expected an integer <= 100000000"}}) {
    fs::copy_file(hostile_drives / file, tmp / "T1_01" / "drive.json", fs::copy_options::overwrite_existing);
    auto r = gazedrop("info " + test::shell_quote((tmp / "T1_01").string()));
    EXPECT_EQ(r.exit_code, 1) << file << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(part), std::string::npos) << file << "\n" << r.out << r.err;
  }
}
